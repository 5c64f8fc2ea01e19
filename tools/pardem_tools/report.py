"""Ensemble tables, the claim table and the ensemble figures, from the committed records only.

Every interval is the 95 % percentile bootstrap interval of the mean over realizations
(stats.bootstrap_ci, 10000 resamples, fixed seed); differences between series are paired by seed.
A verdict needs at least MIN_N realizations in every series it uses; otherwise it is "undecided".
Rules (stated in the table's header):
- sign claims ("grows", "> 0"): reproduced if the interval excludes 0 on the claimed side, not
  reproduced if it excludes 0 on the other side, undecided if it contains 0;
- value claims ("about 54 %", "near 5 %"): reproduced if the interval lies inside the paper's value
  +- its tolerance, not reproduced if it lies outside, undecided if it straddles an edge.
"""
import glob
import json
import math
import os

import numpy as np

from . import stats
from .ensemble import GRID

MIN_N = 5
BEGIN, END = "<!-- ensemble-claims:begin (tools/pardem-ensemble report) -->", "<!-- ensemble-claims:end -->"


def load_records(root, series):
    out = {}
    for path in sorted(glob.glob(os.path.join(root, series, "seed*.json"))):
        with open(path) as f:
            rec = json.load(f)
        out[rec["seed"]] = rec
    return out


def scalar(recs, key):
    return {s: r["scalars"].get(key) for s, r in recs.items()}


def _fmt(x, pct=False):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return ("%.1f %%" % (100 * x)) if pct else ("%.3g" % x)


def interval_text(d, pct=False):
    if d["n"] == 0:
        return "no realization"
    if d["n"] < 2:
        return "%s (n = 1)" % _fmt(d["mean"], pct)
    return "%s [%s, %s] (n = %d)" % (_fmt(d["mean"], pct), _fmt(d["ci"][0], pct), _fmt(d["ci"][1], pct), d["n"])


def sign_verdict(ds, side=+1):
    """ds: list of describe() dicts that must all have the claimed sign."""
    if any(d["n"] < MIN_N for d in ds):
        return "undecided (n < %d)" % MIN_N
    if all(side * d["ci"][0] > 0 if side > 0 else d["ci"][1] < 0 for d in ds):
        return "reproduced"
    if any((d["ci"][1] < 0) if side > 0 else (d["ci"][0] > 0) for d in ds):
        return "not reproduced"
    return "undecided (interval contains 0)"


def band_verdict(ds, lo, hi):
    if any(d["n"] < MIN_N for d in ds):
        return "undecided (n < %d)" % MIN_N
    if all(lo <= d["ci"][0] and d["ci"][1] <= hi for d in ds):
        return "reproduced"
    if any(d["ci"][1] < lo or d["ci"][0] > hi for d in ds):
        return "not reproduced"
    return "undecided (interval straddles the tolerance)"


MAIN = {"0.1": "mu0.1", "0.01": "mu0.01", "0": "mu0"}


def claim_sets(cfg):
    """[(file-name suffix, {mu: series})]: the main series, then each [[claim_set]] of the campaign
    (its series standing for those mu, the main series for the others)."""
    return [("", dict(MAIN))] + [("-" + cs["name"], dict(MAIN, **cs["series"])) for cs in cfg.get("claim_set", [])]


def claims(recs, names=MAIN):
    """Rows (claim, paper, ensemble value, verdict) from the records of the series that `names`
    gives for each mu (the main series by default; a claim set of the campaign substitutes others,
    e.g. every mu from the common frictionless preparation)."""
    m1, m01, m0 = (recs.get(names.get(mu, ""), {}) for mu in ("0.1", "0.01", "0"))
    rows = []

    def each(key, series=(("0", m0), ("0.01", m01), ("0.1", m1)), pct=False):
        ds = [stats.describe(scalar(r, key).values()) for _, r in series]
        return ds, "; ".join("mu %s: %s" % (mu, interval_text(d, pct)) for (mu, _), d in zip(series, ds))

    def pair(a, b, key, pct=False):
        return stats.paired(scalar(a, key), scalar(b, key))

    ds, txt = each("s_dev_drop")
    rows.append(("S_dev rises to a maximum, then decreases (smoothed max - value at tau 0.5 > 0)",
                 "decreases slightly", txt, sign_verdict(ds)))
    p1, p2 = pair(m1, m01, "s_dev_peak"), pair(m01, m0, "s_dev_peak")
    rows.append(("S_dev maximum grows with mu (paired: mu 0.1 - 0.01, mu 0.01 - 0)", "grows",
                 "%s; %s" % (interval_text(p1), interval_text(p2)), sign_verdict([p1, p2])))
    p1, p2 = pair(m1, m01, "s_dev_peak90_strain"), pair(m01, m0, "s_dev_peak90_strain")
    rows.append(("strain of the S_dev maximum grows with mu (90 %-of-max strain, %, paired)", "grows",
                 "%s; %s" % (interval_text(p1), interval_text(p2)), sign_verdict([p1, p2])))
    ds, txt = each("f_dev_peak_strain")
    rows.append(("F_dev peaks near 5 % deviatoric strain for all mu (smoothed maximum, %; tolerance 4-6 %)",
                 "5 % (tau_m = 0.17)", txt, band_verdict(ds, 4.0, 6.0)))
    ds, txt = each("f_dev_fall_fraction", pct=True)
    rows.append(("F_dev falls towards zero after its peak (1 - F(0.5)/F_max > 50 %)", "falls towards zero", txt,
                 band_verdict(ds, 0.5, 1.0)))
    p1, p2 = pair(m0, m01, "f_dev_peak"), pair(m01, m1, "f_dev_peak")
    rows.append(("peak F_dev decreases with mu (paired: mu 0 - 0.01, mu 0.01 - 0.1)", "decreases (group's papers)",
                 "%s; %s" % (interval_text(p1), interval_text(p2)), sign_verdict([p1, p2])))
    rise = late_rise(m1)
    rows.append(("mu = 0.1: F_dev rises again towards tau = 0.5 (F(0.5) - F at the minimum of the ensemble mean over tau 0.3-0.5)",
                 "from tau_r = 0.35 to a local maximum at 0.5", interval_text(rise), sign_verdict([rise])))
    ds1, t1 = each("stress_axial_tau1")
    ds2, t2 = each("fabric_axial_norm_tau1")
    rows.append(("after unloading (tau = 1) stress and fabric are not isotropic (signed axial measures, < 0 lateral)",
                 "not isotropic", "stress: %s. fabric/tr F: %s" % (t1, t2), sign_verdict(ds1 + ds2, -1)))
    ds1, t1 = each("stress_axial_cross_after_reversal")
    ds2, t2 = each("fabric_axial_norm_cross_after_reversal")
    rows.append(("unloading: the stress and the fabric turn lateral (zero crossing of the signed measures, strain unloaded since tau = 0.5, %)",
                 "delayed reversal (Fig. 1 plots abs(S_dev))", "stress: %s. fabric: %s" % (t1, t2), "measured (no paper value)"))
    ds, txt = each("sliding_mean_cycle", series=(("0.1", m1),), pct=True)
    rows.append(("mu = 0.1: most contacts stick (sliding fraction, mean over the cycle < 50 %)", "most stick, very few slide",
                 txt, band_verdict(ds, 0.0, 0.5)))
    for key, paper in (("phi_wst_window_tau0.5", 0.54), ("phi_sst_window_tau0.5", 0.46)):
        ds, txt = each(key, series=(("0.1", m1),), pct=True)
        rows.append(("mu = 0.1, tau = 0.5: %s (window-averaged, tolerance +- 3 points)" %
                     ("weak sticking" if "wst" in key else "strong sticking"), "%d %%" % round(100 * paper), txt,
                     band_verdict(ds, paper - 0.03, paper + 0.03)))
    ds, txt = each("early_weak_sliding_unload_minus_load", series=(("0.1", m1),), pct=True)
    rows.append(("mu = 0.1: weak sliding rises more strongly after reversal (window mean at tau 0.55 - at tau 0.05)",
                 "stronger on unloading", txt, sign_verdict(ds)))
    ds1, t1 = each("sliding_window_decay_loading", series=(("0.1", m1),), pct=True)
    ds2, t2 = each("sliding_window_decay_unloading", series=(("0.1", m1),), pct=True)
    rows.append(("mu = 0.1: sliding decays at tau = 0.5 and 1 (window value / branch maximum < 50 %)", "decays",
                 "tau 0.5: %s. tau 1: %s" % (t1, t2), band_verdict(ds1 + ds2, 0.0, 0.5)))
    p1, p2 = pair(m01, m1, "s_dev_roughness"), pair(m0, m01, "s_dev_roughness")
    rows.append(("lower mu: larger fluctuations (rms 2nd difference of S_dev on the tau grid, paired: 0.01 - 0.1, 0 - 0.01)",
                 "larger", "%s; %s" % (interval_text(p1), interval_text(p2)), sign_verdict([p1, p2])))
    ds, txt = each("a2_mean_fn_tau0.5", series=(("0.1", m1),))
    rows.append(("mu = 0.1, tau = 0.5: strong forces vertical (a2 of mean f_n > 0)", "vertical", txt, sign_verdict(ds)))
    ds, txt = each("a2_density_tau0.5", series=(("0.1", m1),))
    rows.append(("mu = 0.1, tau = 0.5: more contacts horizontal (a2 of P(theta) < 0)", "many more horizontal", txt,
                 sign_verdict(ds, -1)))
    ds, txt = each("a2_mean_mobilization_tau0.5", series=(("0.1", m1),))
    rows.append(("mu = 0.1, tau = 0.5: friction mobilized perpendicular to the axis (a2 of mobilization < 0)",
                 "mostly perpendicular", txt, sign_verdict(ds, -1)))
    p = stats.paired({s: abs(v) if v is not None else None for s, v in scalar(m1, "a4_density_tau0.5").items()},
                     {s: abs(v) if v is not None else None for s, v in scalar(m0, "a4_density_tau0.5").items()})
    rows.append(("order-four contact anisotropy with friction (abs(a4) of P(theta) at tau 0.5, paired mu 0.1 - 0)",
                 "with friction", interval_text(p), sign_verdict([p])))
    return rows


def late_rise(recs):
    """F(0.5) - F(tau*) per realization, tau* the minimum of the ensemble-mean F_dev over tau
    0.3-0.5 (a location fixed by the ensemble, so the per-realization difference is unbiased)."""
    if not recs:
        return stats.describe([])
    Y = np.array([r["curves"]["f_dev"] for r in recs.values()], dtype=float)
    mean, _, _ = stats.mean_sem(Y)
    win = (GRID >= 0.3) & (GRID <= 0.5)
    j = np.flatnonzero(win)[int(np.nanargmin(mean[win]))]
    k = int(np.argmin(np.abs(GRID - 0.5)))
    d = stats.describe(Y[:, k] - Y[:, j])
    d["tau_min"] = float(GRID[j])
    return d


CONTROL_KEYS = ("v0", "p0", "C0", "s_dev_peak", "s_dev_peak90_strain", "f_dev_peak", "f_dev_peak_strain",
                "stress_axial_cross_after_reversal", "fabric_axial_norm_cross_after_reversal", "sliding_mean_cycle",
                "phi_wst_window_tau0.5", "phi_sst_window_tau0.5", "s_dev_roughness")


def control_table(cfg, recs):
    """Each protocol control against its main series: the paired difference (control - main, by
    seed) with its 95 % interval, next to the main series' standard error; "effect" when the
    interval excludes 0 and the difference is at least one standard error of the main series
    (smaller: "detected, below the main series' standard error", a systematic shift the ensemble
    cannot resolve in the measure itself), "none detected" when it contains 0, "undecided" below
    MIN_N paired realizations."""
    lines = ["| control | what | quantity | control - main, paired [95 % CI] (n) | main series: mean, standard error | effect |",
             "|---|---|---|---|---|---|"]
    for s in cfg["series"]:
        main = s.get("control_of")
        if not main or not recs.get(s["name"]) or not recs.get(main):
            continue
        for k in CONTROL_KEYS:
            d = stats.paired(scalar(recs[s["name"]], k), scalar(recs[main], k))
            m = stats.describe(scalar(recs[main], k).values())
            if d["n"] == 0:
                continue
            z = d["mean"] / m["sem"] if m["sem"] > 0 else math.inf
            if d["n"] < MIN_N:
                effect = "undecided (n < %d)" % MIN_N
            elif not (d["ci"][0] > 0 or d["ci"][1] < 0):
                effect = "none detected"
            elif abs(z) < 1:
                effect = "detected, below the main series' standard error (%.1f)" % z
            else:
                effect = "effect (%.1f standard errors)" % z
            lines.append("| %s | %s | %s | %s | %s, %s | %s |" % (s["name"], s.get("what", ""), k, interval_text(d),
                                                              _fmt(m["mean"]), _fmt(m["sem"]), effect))
    return "\n".join(lines) if len(lines) > 2 else ""


def claim_table(recs, names=MAIN):
    lines = ["| claim | the paper | ensemble mean [95 % CI] | verdict |", "|---|---|---|---|"]
    for c, p, v, verdict in claims(recs, names):
        lines.append("| %s | %s | %s | %s |" % (c, p, v, verdict))
    return "\n".join(lines)


def series_table(cfg, recs):
    keys = ("v0", "p0", "C0", "relax_end_t", "max_inertial_number", "s_dev_peak", "s_dev_peak_strain",
            "s_dev_peak90_strain", "s_dev_drop", "f_dev_peak", "f_dev_peak_strain", "f_dev_peak90_strain",
            "f_dev_tau0.5", "stress_axial_tau1", "fabric_axial_norm_tau1", "stress_axial_cross_strain",
            "fabric_axial_norm_cross_strain", "sliding_mean_loading", "sliding_mean_cycle",
            "phi_wst_window_tau0.5", "phi_sst_window_tau0.5", "early_weak_sliding_unload_minus_load",
            "s_dev_roughness", "a2_density_tau0.5", "a4_density_tau0.5", "a2_mean_fn_tau0.5")
    names = [s["name"] for s in cfg["series"] if recs.get(s["name"])]
    lines = ["| quantity | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    for k in keys:
        lines.append("| %s | %s |" % (k, " | ".join(interval_text(stats.describe(scalar(recs[n], k).values()))
                                                   for n in names)))
    return "\n".join(lines)


def intermittency_table(recs):
    lines = ["| series | quantity | branch | tau_int (time units) | tau_int (rows) | rms about the %g-tau window mean | resolved |"
             % 0.01, "|---|---|---|---|---|---|---|"]
    for name, rs in recs.items():
        for q in ("phi_wsl", "phi_ssl", "phi_wst", "phi_sst", "e_kin"):
            for br in ("loading", "unloading"):
                vals = [r["intermittency"][q][br] for r in rs.values() if r["intermittency"][q][br]]
                if not vals:
                    continue
                t = stats.describe([v["tau_int_time"] for v in vals])
                rw = stats.describe([v["tau_int_rows"] for v in vals])
                rms = stats.describe([v["rms"] for v in vals])
                lines.append("| %s | %s | %s | %s | %s | %s | %d of %d |" % (
                    name, q, br, interval_text(t), _fmt(rw["mean"]), _fmt(rms["mean"]),
                    sum(v["resolved"] for v in vals), len(vals)))
    return "\n".join(lines)


def write_series_summary(cfg, series, records):
    """docs/ensemble/<series>.md (beside the records folder) from the records of one series."""
    recs = {series: load_records(records, series)}
    text = ["# Ensemble series %s" % series, "",
            "Written by `tools/pardem-ensemble run --series %s` from the records in records/%s/ (%d realizations, "
            "seeds %s). Mean [95 %% bootstrap CI] (n)." % (series, series, len(recs[series]), sorted(recs[series])),
            "", series_table(cfg, recs), "", "## Intermittency", "", intermittency_table(recs), ""]
    path = os.path.join(records, "..", "%s.md" % series)
    with open(path, "w") as f:
        f.write("\n".join(text))
    return path


def write_report(cfg, figures, reproduction, records, runs):
    """The claim table (into `reproduction`, between its markers), summary.json beside the
    records folder and the ensemble figures (into `figures`; the quick look from `runs`)."""
    from . import report_figures  # matplotlib: only for the report
    os.makedirs(records, exist_ok=True)
    recs = {s["name"]: load_records(records, s["name"]) for s in cfg["series"]}
    counts = ", ".join("%s: %d" % (k, len(v)) for k, v in recs.items())
    controls = control_table(cfg, recs)
    sets = []
    for cs, (_, names) in zip(cfg.get("claim_set", []), claim_sets(cfg)[1:]):
        sets += ["The claim table again, %s (series: %s):" % (cs["title"], ", ".join(
            "mu %s = %s" % (mu, names[mu]) for mu in ("0", "0.01", "0.1"))), "", claim_table(recs, names), ""]
    block = "\n".join([BEGIN, "", "Realizations per series: %s (campaign: %d seeds each). Verdicts need n >= %d in every "
                       "series used; intervals are 95 %% bootstrap intervals of the mean, differences between mu "
                       "paired by seed." % (counts, len(cfg["seeds"]), MIN_N), "", claim_table(recs), ""]
                      + (["Protocol controls (each against its main series, paired by seed):", "", controls, ""]
                         if controls else []) + sets + [END])
    if os.path.exists(reproduction):
        text = open(reproduction).read()
        if BEGIN in text and END in text:
            text = text[:text.index(BEGIN)] + block + text[text.index(END) + len(END):]
        else:
            text += "\n" + block + "\n"
        with open(reproduction, "w") as f:
            f.write(text)
    written = report_figures.ensemble_figures(recs, figures, runs, claim_sets(cfg))
    summary = {k: {s: r["scalars"] for s, r in v.items()} for k, v in recs.items()}
    with open(os.path.join(records, "..", "summary.json"), "w") as f:
        json.dump(summary, f, indent=0, sort_keys=True)
    print(block)
    for p in written:
        print("wrote " + p)
