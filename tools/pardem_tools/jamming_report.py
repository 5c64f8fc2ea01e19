"""The report of tools/pardem-jamming (``report DIR...``): phi_J over seeds for each protocol, and the
power laws above it, p ~ (phi - phi_J)^alpha and C* - 6 ~ (phi - phi_J)^beta, pooled and per seed
(docs/jamming.md; the protocols are in jamming.py)."""
import json
import math
import os
import sys

import numpy as np


def fit_power(x, y):
    """y = A x^b by least squares in log-log: (b, standard error of b, A)."""
    lx, ly = np.log(np.asarray(x)), np.log(np.asarray(y))
    A = np.vstack([lx, np.ones_like(lx)]).T
    coef = np.linalg.lstsq(A, ly, rcond=None)[0]
    n = len(lx)
    resid = ly - A @ coef
    s2 = float(resid @ resid) / max(n - 2, 1)
    cov = s2 * np.linalg.inv(A.T @ A)
    return float(coef[0]), float(math.sqrt(cov[0, 0])), float(math.exp(coef[1]))


def report(paths, out):
    recs = []
    for p in paths:
        f = p if p.endswith(".json") else os.path.join(p, "jamming.json")
        if not os.path.isfile(f):
            print("%s: no jamming.json (not finished), left out" % p, file=sys.stderr)
            continue
        with open(f) as fh:
            rec = json.load(fh)
        if os.path.isabs(rec.get("start") or ""):  # shown relative to the seeds' folder: no machine's paths in a committed report
            rec["start"] = os.path.relpath(rec["start"], os.path.dirname(os.path.dirname(os.path.abspath(f))))
        recs.append(rec)
    if not recs:
        sys.exit("no jamming.json under " + " ".join(paths))
    lines, summary = [], {}
    for protocol in ("compression", "decompression"):
        sel = [r for r in recs if r.get("protocol", "compression") == protocol]
        if sel:
            text, summary[protocol] = protocol_report(sel, protocol)
            lines += text
    text = "\n".join(lines) + "\n"
    if out:
        with open(out, "w") as f:
            f.write(text)
        with open(os.path.splitext(out)[0] + ".json", "w") as f:
            json.dump({"protocols": summary, "records": recs}, f, indent=1)
    print(text)


def mean_sem(x):
    x = np.asarray(x, dtype=float)
    sd = float(x.std(ddof=1)) if len(x) > 1 else float("nan")
    return float(x.mean()), sd / math.sqrt(len(x)) if len(x) > 1 else float("nan"), sd


def seed_table(recs, down):
    """The per-seed table: phi_J and its bracket (and, decompression, the linear p(phi) zero and the cost)."""
    if down:
        lines = ["| seed | phi_J (bracket centre) | bracket +- | p(phi) linear zero | +- | points | minimisations | "
                 "evaluations | wall s |", "|---|---|---|---|---|---|---|---|---|"]
        for r in recs:
            e = r.get("phi_J_linear_p") or {}
            lines.append("| %d | %.6f | %.1e | %s | %s | %s | %d | %d | %.0f |" % (
                r["seed"], r["phi_J"], r["phi_J_half_bracket"],
                "%.6f" % e["phi_J"] if e else "-", "%.1e" % e["se"] if e else "-", e.get("points", "-"),
                len(r["steps"]), sum(s["evaluations_total"] for s in r["steps"]), r.get("wall_seconds", float("nan"))))
        return lines
    lines = ["| seed | phi_J | bracket +- | steps |", "|---|---|---|---|"]
    for r in recs:
        lines.append("| %d | %.6f | %.1e | %d |" % (r["seed"], r["phi_J"], r["phi_J_half_bracket"], len(r["steps"])))
    return lines


def jammed(s):
    """A point that enters the fits. A compressed state that minimised to zero energy (it found an
    unjammed minimum: near phi_J jammed and unjammed minima coexist, the path decides) is listed but
    left out of the means."""
    return s["stop"] == "converged" and s["jammed"] and s["c_star"] > 6


def points_table(recs, down):
    """The jammed points above phi_J, averaged over the seeds at each phi (decompression) or dphi."""
    key = "volume_fraction" if down else "dphi"
    lines = ["| %s | jammed / seeds | phi - phi_J (mean) | p (mean) | C (mean) | C* (mean) | rattlers (mean) |" %
             ("phi" if down else "phi - phi_J"), "|---|---|---|---|---|---|---|"]
    for k in sorted(set(round(s[key], 7) for r in recs for s in r["above"])):
        every = [s for r in recs for s in r["above"] if round(s[key], 7) == k]
        sel = [s for s in every if jammed(s)] or [{"pressure": np.nan, "coordination": np.nan, "c_star": np.nan,
                                                   "rattlers": np.nan, "dphi": np.nan}]
        lines.append("| %s | %d / %d | %.2e | %.5g | %.4f | %.4f | %.0f |" % (
            ("%.5f" % k) if down else ("%.0e" % k), sum(jammed(s) for s in every), len(every),
            np.mean([s["dphi"] for s in sel]), np.mean([s["pressure"] for s in sel]),
            np.mean([s["coordination"] for s in sel]), np.mean([s["c_star"] for s in sel]),
            np.mean([s["rattlers"] for s in sel])))
    return lines


def per_seed_fits(recs, fits):
    """The exponents fitted to each seed's own points. The pooled fit's errors treat the points as
    independent, but each seed's points share its phi_J: the spread of the per-seed exponents is the
    honest uncertainty. Adds fits["per_seed"]; returns the report's lines."""
    per_seed = []
    for r in recs:
        own = [s for s in r["above"] if jammed(s) and s["dphi"] > 0]
        if len(own) >= 3:
            x = [s["dphi"] for s in own]
            per_seed.append((r["seed"], fit_power(x, [s["pressure"] for s in own])[0],
                             fit_power(x, [s["c_star"] - 6.0 for s in own])[0]))
    if len(per_seed) < 2:
        return []
    al, be = np.array([q[1] for q in per_seed]), np.array([q[2] for q in per_seed])
    n = len(per_seed)
    fits["per_seed"] = {"seeds": [q[0] for q in per_seed], "alpha": al.tolist(), "beta": be.tolist(),
                        "alpha_mean": float(al.mean()), "alpha_se": float(al.std(ddof=1) / math.sqrt(n)),
                        "beta_mean": float(be.mean()), "beta_se": float(be.std(ddof=1) / math.sqrt(n))}
    f = fits["per_seed"]
    return ["per-seed fits (seeds with >= 3 jammed points): alpha = %.3f +- %.3f, beta = %.3f +- %.3f "
            "(mean +- standard error over %d seeds; alpha %s, beta %s)" %
            (f["alpha_mean"], f["alpha_se"], f["beta_mean"], f["beta_se"], n,
             " ".join("%.3f" % v for v in al), " ".join("%.3f" % v for v in be)), ""]


def protocol_report(recs, protocol):
    phis = np.array([r["phi_J"] for r in recs])
    n = len(phis)
    down = protocol == "decompression"
    lines = ["# phi_J of N = %d, w = 1.5, mu = 0, %s protocol (tools/pardem-jamming report)" %
             (recs[0]["count"], protocol), ""] + seed_table(recs, down)
    mean, sem, sd = mean_sem(phis)
    summary = {"phi_J": phis.tolist(), "mean": mean, "sem": sem, "sd": sd, "seeds": [r["seed"] for r in recs]}
    lines += ["", "phi_J = %.5f +- %.5f (mean +- standard error over %d seeds; standard deviation %.5f)" %
              (mean, sem, n, sd)]
    lin = [r["phi_J_linear_p"]["phi_J"] for r in recs if r.get("phi_J_linear_p")]
    if lin:
        m2, se2, sd2 = mean_sem(lin)
        summary["linear_p"] = {"phi_J": lin, "mean": m2, "sem": se2, "sd": sd2}
        lines.append("zero of the linear p(phi) fits: %.5f +- %.5f (mean +- standard error over %d seeds; "
                     "standard deviation %.5f)" % (m2, se2, len(lin), sd2))
    lines.append("")
    # Fits over every seed's jammed points (dphi measured from that seed's phi_J).
    d, p, cs = [], [], []
    for r in recs:
        for s in r["above"]:
            if jammed(s) and s["dphi"] > 0:
                d.append(s["dphi"])
                p.append(s["pressure"])
                cs.append(s["c_star"] - 6.0)
    fits = {}
    if len(d) >= 3:
        fits["alpha"] = fit_power(d, p)
        fits["beta"] = fit_power(d, cs)
        lines += points_table(recs, down)
        lines += ["", "p ~ (phi - phi_J)^alpha: alpha = %.3f +- %.3f (least squares in log-log, %d points)" %
                  (fits["alpha"][0], fits["alpha"][1], len(d)),
                  "C* - 6 ~ (phi - phi_J)^beta: beta = %.3f +- %.3f, prefactor %.2f" %
                  (fits["beta"][0], fits["beta"][1], fits["beta"][2]), ""]
        lines += per_seed_fits(recs, fits)
    summary["fits"] = fits
    return lines, summary
