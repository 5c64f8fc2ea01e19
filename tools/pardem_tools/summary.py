"""A run's key numbers, to check a reproduction against the paper (physics.md section 6).

N, mu, v0 (volume fraction at tau = 0), T, the largest inertial number of the deform phases; the
peak of S_dev and of F_dev over the loading half-cycle with the deviatoric strain and tau where
they occur, their values at tau = 0.5 and 1; whether F_dev rises again late in the loading (the
paper: for mu = 0.1 from tau ~ 0.35 to a local maximum at 0.5); the four contact fractions at
tau = 0.5; the largest sliding fraction; C and p at tau = 0, 0.5, 1. Values "at tau" are those of
the nearest deform row.

CLI (tools/pardem-summary): ``tools/pardem-summary RUN_DIR [...] [--json]``.
"""
import argparse
import json
import math
import os
import sys

import numpy as np

from .timeseries import TimeSeries

RISE_WINDOW = (0.3, 0.5)   # where the late rise of F_dev is looked for


def _at(ts, key, tau):
    row = ts.row_at_tau(tau)
    return None if row is None else float(ts[key][row])


def _peak(ts, key, rows):
    """(value, strain_dev in %, tau) of the maximum of ts[key] over a boolean row mask."""
    idx = np.flatnonzero(rows)
    if idx.size == 0:
        return None
    i = idx[np.argmax(ts[key][idx])]
    return {"value": float(ts[key][i]), "strain_dev_percent": 100.0 * float(ts["strain_dev"][i]),
            "tau": float(ts["tau"][i])}


def fdev_rise(ts, window=RISE_WINDOW):
    """The late rise of F_dev in the loading half: the minimum of F_dev for tau in ``window``,
    the maximum after it (up to the window's end), the rise between them, a noise level (median
    absolute change between consecutive rows in the window) and ``rises`` = rise > 3 x noise."""
    rows = np.flatnonzero(ts.loading & (ts["tau"] >= window[0]) & (ts["tau"] <= window[1]))
    if rows.size < 3:
        return None
    f, tau = ts["f_dev"][rows], ts["tau"][rows]
    k = int(np.argmin(f))
    j = k + int(np.argmax(f[k:]))
    noise = float(np.median(np.abs(np.diff(f))))
    rise = float(f[j] - f[k])
    return {"tau_min": float(tau[k]), "f_min": float(f[k]), "tau_max": float(tau[j]), "f_max": float(f[j]),
            "rise": rise, "noise": noise, "rises": bool(j > k and rise > 3.0 * noise)}


def summarize(run):
    """The summary of one run as a dict (None where the run has no data for an entry)."""
    ts = run if isinstance(run, TimeSeries) else TimeSeries(run)
    deform = ts.deform
    s = {"run": ts.run_dir, "N": ts.particles, "mu": ts.mu, "period": ts.period, "v_max_job": ts.v_max,
         "rows": len(ts), "deform_rows": int(deform.sum()), "polar_groups": len(ts.polar)}
    s["v0"] = _at(ts, "volume_fraction", 0.0)
    s["v_max"] = float(np.max(ts["volume_fraction"][deform])) if deform.any() else None
    s["max_inertial_number"] = float(np.max(ts["inertial_number"][deform])) if deform.any() else None
    s["s_dev_peak"] = _peak(ts, "s_dev", ts.loading)
    s["f_dev_peak"] = _peak(ts, "f_dev", ts.loading)
    for key in ("s_dev", "f_dev"):
        for tau in (0.5, 1.0):
            s["%s_tau%g" % (key, tau)] = _at(ts, key, tau)
    s["f_dev_rise"] = fdev_rise(ts)
    s["fractions_tau0.5"] = {k: _at(ts, k, 0.5) for k in ("phi_wsl", "phi_ssl", "phi_wst", "phi_sst")}
    if deform.any():
        sliding = ts["phi_wsl"] + ts["phi_ssl"]
        idx = np.flatnonzero(deform)
        i = idx[np.argmax(sliding[idx])]
        s["sliding_max"] = {"value": float(sliding[i]), "tau": float(ts["tau"][i]),
                            "strain_dev_percent": 100.0 * float(ts["strain_dev"][i]),
                            "note": "mu = 0: every contact slides by definition" if ts.mu == 0 else ""}
    else:
        s["sliding_max"] = None
    for tau in (0.0, 0.5, 1.0):
        s["tau%g" % tau] = {"C": _at(ts, "coordination", tau), "p": _at(ts, "pressure", tau),
                            "volume_fraction": _at(ts, "volume_fraction", tau)}
    s["notes"] = list(ts.notes)
    return s


def _f(x, fmt="%.4g"):
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else fmt % x


def format_summary(s):
    """Human-readable lines of a summary dict."""
    out = ["run %s" % s["run"],
           "  N %s, mu %s, v0 %s, T %s, v_max %s (job %s), max inertial number (deform) %s"
           % (s["N"], _f(s["mu"]), _f(s["v0"]), _f(s["period"]), _f(s["v_max"]), _f(s["v_max_job"]),
              _f(s["max_inertial_number"], "%.3g")),
           "  rows %d (deform %d), polar groups %d" % (s["rows"], s["deform_rows"], s["polar_groups"])]
    for key, name in (("s_dev", "S_dev"), ("f_dev", "F_dev")):
        pk = s[key + "_peak"]
        peak = ("%.4g at strain_dev %.2f %% (tau %.3f)" % (pk["value"], pk["strain_dev_percent"], pk["tau"])) if pk else "-"
        out.append("  %s peak (loading) %s; at tau 0.5: %s, tau 1: %s"
                   % (name, peak, _f(s[key + "_tau0.5"]), _f(s[key + "_tau1"])))
    r = s["f_dev_rise"]
    if r:
        out.append("  F_dev late rise (tau %.2f-%.2f): min %.4g at tau %.3f, max %.4g at tau %.3f, rise %.3g "
                   "(noise %.2g): %s" % (RISE_WINDOW + (r["f_min"], r["tau_min"], r["f_max"], r["tau_max"], r["rise"],
                                                        r["noise"], "rises again" if r["rises"] else "no rise")))
    fr = s["fractions_tau0.5"]
    total = sum(v for v in fr.values() if v is not None) if all(v is not None for v in fr.values()) else None
    out.append("  fractions at tau 0.5: wsl %s, ssl %s, wst %s, sst %s (sum %s)"
               % (_f(fr["phi_wsl"]), _f(fr["phi_ssl"]), _f(fr["phi_wst"]), _f(fr["phi_sst"]), _f(total, "%.12g")))
    sm = s["sliding_max"]
    if sm:
        out.append("  sliding fraction max %.4g at tau %.3f (strain_dev %.2f %%)%s"
                   % (sm["value"], sm["tau"], sm["strain_dev_percent"], ("; " + sm["note"]) if sm["note"] else ""))
    for tau in (0.0, 0.5, 1.0):
        d = s["tau%g" % tau]
        out.append("  tau %-3g: C %s, p %s, v %s" % (tau, _f(d["C"]), _f(d["p"]), _f(d["volume_fraction"])))
    out += ["  note: " + n for n in s["notes"]]
    return "\n".join(out)


def expand_runs(dirs):
    """Run folders: a folder without a time series but with task folders (a job array of
    tools/pardem-submit, <key>=<value>/) stands for its tasks, in the order of their values."""
    out = []
    for d in dirs:
        tasks = [os.path.join(d, n) for n in os.listdir(d) if "=" in n and os.path.isdir(os.path.join(d, n))] \
            if os.path.isdir(d) and not os.path.exists(os.path.join(d, "timeseries.h5")) else []

        def value(p):
            v = os.path.basename(p).split("=", 1)[1]
            try:
                return (0, float(v), v)
            except ValueError:
                return (1, 0.0, v)
        out += sorted(tasks, key=value) if tasks else [d]
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(prog="pardem-summary", description="Key numbers of pardem-mpi runs.")
    ap.add_argument("runs", nargs="+", metavar="RUN_DIR",
                    help="a run's output directory, or a job array's (its <key>=<value>/ task folders)")
    ap.add_argument("--json", action="store_true", help="print a JSON list, one object per run")
    args = ap.parse_args(argv)
    summaries = [summarize(r) for r in expand_runs(args.runs)]
    if args.json:
        print(json.dumps(summaries, indent=1))
    else:
        print("\n\n".join(format_summary(s) for s in summaries))
    return 0


if __name__ == "__main__":
    sys.exit(main())
