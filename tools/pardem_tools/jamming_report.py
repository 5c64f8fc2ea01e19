"""The report of tools/pardem-jamming (``report DIR...``, or ``report --from-json FILE`` from an
earlier report's records): phi_J over seeds for each protocol, and the power laws above it,
p ~ (phi - phi_J)^alpha and C* - 6 ~ (phi - phi_J)^beta, pooled and per seed, with phi_J the
bracket's centre and with phi_J fitted, and C* - 6 ~ p^gamma, which needs no phi_J
(docs/jamming.md; the protocols are in jamming.py, the decisions in jamming_decide.py)."""
import json
import math
import os
import sys

import numpy as np

from .jamming_decide import redecide
from .jamming_fits import fit_power, fit_power_free


def load(paths, from_json):
    """The records: each run folder's jamming.json, then the records of earlier reports' .json."""
    recs = []
    for f in from_json:
        with open(f) as fh:
            recs += json.load(fh)["records"]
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
    return recs


def report(paths, out, from_json=()):
    recs = load(paths, from_json)
    if not recs:
        sys.exit("no jamming.json under " + " ".join(paths))
    lines, summary = [], {}
    for protocol in ("compression", "decompression"):
        sel = [r for r in recs if r.get("protocol", "compression") == protocol]
        if sel:
            notes = [n for r in sel for n in redecide(r)]  # before anything is computed from the brackets
            text, summary[protocol] = protocol_report(sel, protocol, notes)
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


def capped_lines(notes):
    if not notes:
        return []
    return ["", "Steps still at the iteration cap after their continuations, decided by isostaticity (a jammed "
            "periodic packing of N' non-rattlers has C* >= Z_iso(N') = 6 (1 - 1/N') + 2/N', Goodrich, Liu & Nagel, "
            "PRL 109, 095704 (2012); below it: unjammed; at or above it the energy decides, undecided):", ""] + \
        ["- " + n for n in notes]


def protocol_report(recs, protocol, notes=()):
    phis = np.array([r["phi_J"] for r in recs])
    n = len(phis)
    down = protocol == "decompression"
    lines = ["# phi_J of N = %d, w = 1.5, mu = 0, %s protocol (tools/pardem-jamming report)" %
             (recs[0]["count"], protocol), ""] + seed_table(recs, down) + capped_lines(notes)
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
        lines += free_fits(recs, fits)
    summary["fits"] = fits
    return lines, summary


def free_fit_row(r):
    """One seed's fits that do not take phi_J from the bracket: p = A (phi - phi_J)^alpha and
    C* - 6 = B (phi - phi_J)^beta with phi_J free (C_J = 6 fixed: Z_iso(N') is below 6 by 4/N' ~ 4e-4,
    under 2 % of the smallest C* - 6), and C* - 6 = K p^gamma. None below 4 jammed points."""
    own = sorted((s for s in r["above"] if jammed(s)), key=lambda s: s["volume_fraction"])
    if len(own) < 4:
        return None
    phi = [s["volume_fraction"] for s in own]
    p, dc = [s["pressure"] for s in own], [s["c_star"] - 6.0 for s in own]
    fp, fc = fit_power_free(phi, p), fit_power_free(phi, dc)
    gamma, gamma_se, K = fit_power(p, dc)
    # a capped step against this seed's C*(p): a jammed state at its pressure would have C* = 6 + K p^gamma
    capped = [{"volume_fraction": s["volume_fraction"], "pressure": s["pressure"], "c_star": s["c_star"],
               "c_star_jammed": 6.0 + K * s["pressure"] ** gamma}
              for s in r["steps"] if s["stop"] == "max_iterations" and s["pressure"] > 0]
    return {"seed": r["seed"], "p": fp, "c_star": fc, "gamma": gamma, "gamma_se": gamma_se, "K": K,
            "capped": capped}


def free_fits(recs, fits):
    """The per-seed table of free_fit_row and the means over the seeds; adds fits["free_phi_J"]."""
    rows = [q for q in (free_fit_row(r) for r in recs) if q]
    if not rows:
        return []
    lines = ["phi_J fitted (least squares in log, 3 parameters per seed; +- standard errors from the Jacobian, "
             "phi_J's 68 % profile-likelihood interval in brackets; C_J = 6 fixed) and C* - 6 = K p^gamma:", "",
             "| seed | points | phi_J (p fit) | alpha | A | phi_J (C* fit) | beta | B | gamma | K |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for q in rows:
        fp, fc = q["p"], q["c_star"]
        lines.append("| %d | %d | %.6f +- %.1e [%.6f, %.6f] | %.3f +- %.3f | %.0f | %.6f +- %.1e | %.3f +- %.3f "
                     "| %.2f | %.4f +- %.4f | %.4f |" % (
                         q["seed"], fp["points"], fp["phi_J"], fp["phi_J_se"], fp["phi_J_interval"][0],
                         fp["phi_J_interval"][1], fp["alpha"], fp["alpha_se"], fp["A"], fc["phi_J"], fc["phi_J_se"],
                         fc["alpha"], fc["alpha_se"], fc["A"], q["gamma"], q["gamma_se"], q["K"]))
    means = {}
    for key, values in (("phi_J", [q["p"]["phi_J"] for q in rows]), ("alpha", [q["p"]["alpha"] for q in rows]),
                        ("beta", [q["c_star"]["alpha"] for q in rows]), ("gamma", [q["gamma"] for q in rows]),
                        ("beta_over_alpha", [q["c_star"]["alpha"] / q["p"]["alpha"] for q in rows])):
        m, se, sd = mean_sem(values)
        means[key] = {"values": values, "mean": m, "sem": se, "sd": sd}
    fits["free_phi_J"] = {"seeds": rows, "means": means}
    lines += ["", "over %d seeds (mean +- standard error): phi_J = %.6f +- %.6f, alpha = %.3f +- %.3f, "
              "beta = %.3f +- %.3f, beta / alpha = %.3f +- %.3f, gamma = %.4f +- %.4f" % (
                  len(rows), means["phi_J"]["mean"], means["phi_J"]["sem"], means["alpha"]["mean"],
                  means["alpha"]["sem"], means["beta"]["mean"], means["beta"]["sem"],
                  means["beta_over_alpha"]["mean"], means["beta_over_alpha"]["sem"], means["gamma"]["mean"],
                  means["gamma"]["sem"]), ""]
    lines += ["capped step of seed %d at phi = %.7f: p = %.4g, C* = %.4f; a jammed state of that seed at that p "
              "has C* = 6 + K p^gamma = %.4f" % (q["seed"], c["volume_fraction"], c["pressure"], c["c_star"],
                                                  c["c_star_jammed"]) for q in rows for c in q["capped"]]
    return lines + ([""] if lines[-1] else [])
