"""Ensemble tables, the claim table and the ensemble figures, from the committed records only.

Every interval is the 95 % percentile bootstrap interval of the mean over realizations
(stats.bootstrap_ci, 10000 resamples, fixed seed); differences between series are paired by seed.
The rows are claims.py's; the verdict rules are verdicts.py's (a verdict needs MIN_N realizations
in every series it uses).
"""
import glob
import json
import math
import os

from . import stats
from .claims import MAIN, claim_sets, claims, compare_sets
from .verdicts import MIN_N, band_verdict, fmt as _fmt, interval_text, scalar, sign_verdict  # noqa: F401

BEGIN, END = "<!-- ensemble-claims:begin (tools/pardem-ensemble report) -->", "<!-- ensemble-claims:end -->"


def load_records(root, series):
    out = {}
    for path in sorted(glob.glob(os.path.join(root, series, "seed*.json"))):
        with open(path) as f:
            rec = json.load(f)
        out[rec["seed"]] = rec
    return out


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
    for row in claims(recs, names):
        lines.append("| %s | %s | %s | %s |" % row[:4])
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
    main = claim_sets(cfg)[0][1]
    for cs, (_, names) in zip(cfg.get("claim_set", []), claim_sets(cfg)[1:]):
        sets += ["The claim table again, %s (series: %s):" % (cs["title"], ", ".join(
            "mu %s = %s" % (mu, names[mu]) for mu in ("0", "0.01", "0.1"))), "", claim_table(recs, names), ""]
        sets += compare_sets(claims(recs, main), claims(recs, names), cs["title"]) + [""]
    block = "\n".join([BEGIN, "", "Realizations per series: %s (campaign: %d seeds each). Verdicts need n >= %d in every "
                       "series used; intervals are 95 %% bootstrap intervals of the mean, differences between mu "
                       "paired by seed. Main series: %s." % (counts, len(cfg["seeds"]), MIN_N, ", ".join(
                           "mu %s = %s" % (mu, main[mu]) for mu in ("0", "0.01", "0.1"))), "", claim_table(recs, main), ""]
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
