"""accuracy.py's curves and errors: S_dev, p, F_dev of each run (pardem-mpi's time series,
LAMMPS's log), matched in tau, the error metrics against the run compared with, the chaos floors."""
from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np

from accuracy_plan import REPO, SCENES
from pardem_tools.timeseries import TimeSeries  # tools/bench/pardem_tools: a link to tools/pardem_tools


# ---------------------------------------------------------------------------------------------
# Curves and errors

def load_curves(rec: dict) -> dict | None:
    """tau, S_dev, p, F_dev of a run. S_dev and F_dev are the magnitudes sqrt(3 J2) (/ p): the
    signed columns jump by 2 |F_dev| when F_zz - (F_xx + F_yy)/2 changes sign while F_xx != F_yy,
    which happens in the loading half and would dominate any difference metric."""
    if not rec.get("ok"):
        return None
    if rec.get("code") == "lammps":
        return lammps_curves(Path(rec["dir"]) / "log.lammps")
    f = TimeSeries(Path(rec["dir"]) / "out")
    tau = f["tau"].copy()
    tau[f["step"] == 0] = 0.0  # the initial row (before the phase: tau NaN) is tau = 0
    d = {"tau": tau, "s": f["s_dev"], "p": f["pressure"], "f": f["f_dev"], "t": f["t"]}
    d["dt"] = float(f.attrs["dt"])
    d["tc_min"] = float(f.attrs["tc_min"])
    return clean(d)


def clean(d: dict) -> dict:
    keep = ~np.isnan(d["tau"])
    tau = d["tau"][keep]
    _, idx = np.unique(tau, return_index=True)
    for k in ("tau", "s", "p", "f", "t"):
        if k in d and d[k] is not None:
            d[k] = d[k][keep][idx]
    return d


def lammps_curves(logf: Path) -> dict:
    header, rows = None, []
    for line in logf.read_text(errors="replace").splitlines():
        w = line.split()
        if w and w[0] == "Step":
            header = w
        elif header and len(w) == len(header) and w[0].isdigit():
            rows.append([float(x) for x in w])
        elif line.startswith("Loop time"):
            header = None
    a = np.array(rows)
    tau = a[:, 1]
    pxx, pyy, pzz, pxy, pxz, pyz = a[:, 3:9].T
    p = (pxx + pyy + pzz) / 3.0
    sdev = np.sqrt(0.5 * ((pxx - pyy) ** 2 + (pyy - pzz) ** 2 + (pzz - pxx) ** 2)
                   + 3.0 * (pxy ** 2 + pxz ** 2 + pyz ** 2))
    return clean({"tau": tau, "s": sdev / p, "p": p, "f": None, "t": None})


def matched(run: dict, ref: dict, window: tuple):
    lo, hi = window
    hi = min(hi, run["tau"].max(), ref["tau"].max())
    m = (ref["tau"] >= lo - 1e-12) & (ref["tau"] <= hi + 1e-12)
    return ref["tau"][m], m


def errors(run: dict, ref: dict, window: tuple) -> dict:
    """e_S, e_p, e_F of run against ref over the window (docs/accuracy.md), and the maxima."""
    g, m = matched(run, ref, window)
    out = {"rows": int(m.sum())}
    for q in ("s", "p", "f"):
        if run.get(q) is None or ref.get(q) is None:
            continue
        y = np.interp(g, run["tau"], run[q])
        r = ref[q][m]
        if q == "p":
            dev = y / r - 1.0
            out["p"] = float(np.sqrt(np.mean(dev ** 2)))
            out["p_max"] = float(np.max(np.abs(dev)))
        else:
            rng = float(r.max() - r.min())
            out[q] = float(np.sqrt(np.mean((y - r) ** 2)) / rng)
            out[q + "_max"] = float(np.max(np.abs(y - r)) / rng)
            out[q + "_range"] = rng
    return out


def divergence(run: dict, ref: dict) -> dict:
    """|S_dev - S_dev_ref| and |p/p_ref - 1| along the whole run (for the divergence figure)."""
    g, m = matched(run, ref, (0.0, 1.0))
    out = {"tau": g.tolist()}
    for q in ("s", "p"):
        if run.get(q) is None:
            continue
        y = np.interp(g, run["tau"], run[q])
        out[q] = (np.abs(y / ref[q][m] - 1.0) if q == "p" else np.abs(y - ref[q][m])).tolist()
    return out


def deform_period(scene: str) -> float:
    job = tomllib.loads((REPO / SCENES[scene]["job"]).read_text())
    return float(next(p for p in job["phase"] if p.get("kind") == "deform")["period"])


def floor_name(r: dict) -> str:
    return f"{r['code']} {r['integrator']} tc_min/{r['N']}, +{r['amp']:g}"


def analyse(records: list[dict]) -> dict:
    """Errors of every run against the run it is compared with (the reference, or for the floor
    runs the same run unperturbed), per scene; the chaos floors grouped by code, integrator, dt
    and perturbation (min - max over the perturbed particles)."""
    out = {}
    by_scene = {}
    for r in records:
        by_scene.setdefault(r["scene"], []).append(r)
    for scene, recs in by_scene.items():
        cfg = SCENES[scene]
        curves = {r["label"]: load_curves(r) for r in recs}
        labels = {r["label"] for r in recs}
        pref = next((r for r in recs if r["role"] == "ref" and r.get("code") != "lammps"), None)
        res, div = [], {}
        for r in recs:
            code = "lammps" if r.get("code") == "lammps" else "pardem"
            row = {k: r.get(k) for k in ("label", "N", "integrator", "skin", "role", "start", "amp",
                                         "compare_to", "wall_s", "walls", "steps", "rebuilds",
                                         "every_scale", "cpu_share_best", "conditions",
                                         "repeat_identical", "command", "dt")}
            row["code"] = code
            c = curves.get(r["label"])
            base = r.get("compare_to")
            if r["role"] == "ref":
                base = None
            if c is not None and base in labels and curves.get(base) is not None:
                row["err"] = errors(c, curves[base], cfg["window"])
                if cfg["window_full"]:
                    row["err_full"] = errors(c, curves[base], cfg["window_full"])
                row["err_early"] = errors(c, curves[base], cfg["window_early"])
                div[r["label"]] = divergence(c, curves[base])
            if code == "lammps" and "err" in row:
                # LAMMPS's thermo output at step n has the virial of the forces computed before
                # fix deform moved the box at the end of step n: the stress lags its box (and
                # tau) by one step. The same comparison with tau - dt/T for both runs:
                T = deform_period(scene)
                br = next(x for x in recs if x["label"] == base)
                c2 = dict(c, tau=c["tau"] - r["dt"] / T)
                b2 = dict(curves[base], tau=curves[base]["tau"] - br["dt"] / T)
                row["err_lagfix"] = errors(c2, b2, cfg["window"])
            if r["role"] in ("skin", "cadence") and "predictor-N50" in labels:  # against skin 0.1
                row["err_vs_N50"] = errors(c, curves["predictor-N50"], cfg["window"])
                if cfg["window_full"]:
                    row["err_vs_N50_full"] = errors(c, curves["predictor-N50"], cfg["window_full"])
                div[r["label"] + " vs predictor-N50"] = divergence(c, curves["predictor-N50"])
            res.append(row)
        floors = {}
        for x in res:
            if x["role"] == "floor" and "err" in x:
                f = floors.setdefault(floor_name(x), {"code": x["code"], "integrator": x["integrator"],
                                                      "N": x["N"], "amp": x["amp"], "runs": []})
                f["runs"].append(x["label"])
                for q in ("s", "p", "f"):
                    if q in x["err"]:
                        lo, hi = f.get(q, [math.inf, -math.inf])
                        f[q] = [min(lo, x["err"][q]), max(hi, x["err"][q])]
                    if q in x.get("err_early", {}):
                        lo, hi = f.get(q + "_early", [math.inf, -math.inf])
                        f[q + "_early"] = [min(lo, x["err_early"][q]), max(hi, x["err_early"][q])]
                    if "err_full" in x and q in x["err_full"]:
                        lo, hi = f.get(q + "_full", [math.inf, -math.inf])
                        f[q + "_full"] = [min(lo, x["err_full"][q]), max(hi, x["err_full"][q])]
        lref = next((r for r in recs if r["role"] == "ref" and r.get("code") == "lammps"), None)
        md = None
        if lref and pref and curves.get(lref["label"]) is not None and curves.get(pref["label"]) is not None:
            md = errors(curves[lref["label"]], curves[pref["label"]], cfg["window"])
        c0 = curves.get(pref["label"]) if pref else None
        out[scene] = {"runs": res, "floors": floors, "lammps_vs_pardem_ref": md,
                      "dt_tc50": c0["tc_min"] / 50 if c0 else None,
                      "tc_min": c0["tc_min"] if c0 else None, "window": cfg["window"],
                      "window_full": cfg["window_full"], "window_early": cfg["window_early"], "reference": pref["label"] if pref else None,
                      "divergence": div}
    return out
