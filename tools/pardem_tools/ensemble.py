"""One realization's record for the ensemble (small, committed as JSON), and its definitions.

A record holds the run's curves on the common grid ``GRID`` (tau 0 ... 1 in steps of 0.005) and
its scalar measures, so the ensemble tables and figures are recomputed from committed records
without the raw HDF5 files. Choices, stated once:

- smoothing: a centred moving average over ``SMOOTH_TAU`` = 0.02 in tau (stats.smooth; rows
  converted with the run's row spacing), used for peaks, the 90 % peak strain, values at a tau,
  drops and rises, and the zero crossings of the signed measures;
- window-averaged contact classes: the moving average over ``CLASS_WINDOW_TAU`` = 0.01 in tau
  (25 time units at T = 2500); the instantaneous classes are the rows themselves;
- values "at tau": the smoothed curve at the row nearest to tau; the row at tau = 0 is the last
  row of the phase before the cycle (the cycle's first row is one output interval later);
- intermittency: each fraction minus its window average over CLASS_WINDOW_TAU, on tau in
  [0.05, 0.45] (loading) and [0.55, 0.95] (unloading); its integrated autocorrelation time
  (stats.integrated_time) in rows and time units, and its rms. It is resolved only when the
  rows are closer than the time (``resolved``: tau_int >= 3 rows);
- roughness: the rms second difference of S_dev on the common grid over loading (independent
  of the output cadence).
"""
import math
import tomllib

import numpy as np

from . import axial, harmonics, stats
from .timeseries import TimeSeries

GRID = np.round(np.linspace(0.0, 1.0, 201), 6)
SMOOTH_TAU = 0.02
CLASS_WINDOW_TAU = 0.01
CLASSES = ("phi_wsl", "phi_ssl", "phi_wst", "phi_sst")
CURVES = ("strain_dev", "volume_fraction", "pressure", "coordination", "s_dev", "s_dev_signed", "f_dev",
          "f_dev_signed", "stress_axial", "fabric_axial", "fabric_axial_norm") + CLASSES + ("e_kin",)
POLAR_TAUS = (0.0, 0.5, 1.0)


def _half_rows(tau, window):
    dtau = np.median(np.diff(tau)) if tau.size > 1 else window
    return max(0, int(round(0.5 * window / dtau))) if dtau > 0 else 0


def _intermittency(tau, t, x, window):
    rows = {"loading": (tau >= 0.05) & (tau <= 0.45), "unloading": (tau >= 0.55) & (tau <= 0.95)}
    out = {}
    trend = stats.moving_average(tau, x, window)
    for name, sel in rows.items():
        r = (x - trend)[sel]
        if r.size < 20:
            out[name] = None
            continue
        spacing = float(np.median(np.diff(t[sel])))
        tint, m = stats.integrated_time(r)
        out[name] = {"tau_int_rows": tint, "tau_int_time": tint * spacing if math.isfinite(tint) else None,
                     "row_spacing_time": spacing, "rms": float(np.sqrt(np.mean(r * r))),
                     "resolved": bool(math.isfinite(tint) and tint >= 3.0), "rows": int(r.size)}
    return out


class _Cycle:
    """The cycle's rows of one run (tau = 0 first), their smoothed and window-averaged curves."""

    def __init__(self, ts):
        data = dict(ts.data)
        data.update(axial.of_timeseries(ts))
        d = np.flatnonzero(ts.deform)
        tau = data["tau"][d]
        if d.size and d[0] > 0 and tau[0] > 0:   # the state at tau = 0: the previous phase's last row
            d, tau = np.r_[d[0] - 1, d], np.r_[0.0, tau]
        if np.any(np.diff(tau) < 0):
            raise ValueError("%s: deform rows are not in tau order" % ts.path)
        self.d, self.tau, self.t = d, tau, data["t"][d]
        self.col = {k: data[k][d] for k in set(CURVES) | {"inertial_number"}}
        self.h = _half_rows(tau, SMOOTH_TAU)
        self.sm = {k: stats.smooth(self.col[k], self.h) for k in CURVES}
        self.avg = {k: stats.moving_average(tau, self.col[k], CLASS_WINDOW_TAU) for k in CLASSES}
        self.load, self.unload = tau <= 0.5, tau >= 0.5
        self.strain = 100.0 * self.col["strain_dev"]

    def row(self, x):
        return int(np.argmin(np.abs(self.tau - x)))

    def at(self, key, x):
        return float(self.sm[key][self.row(x)])


def _preparation(ts, c):
    data = ts.data
    relax = np.flatnonzero(ts.phase_rows("relax"))
    el = data["e_elastic"] + data["e_elastic_t"] if "e_elastic_t" in data else data["e_elastic"]
    last = relax[-1] if relax.size else None
    return {"v0": float(c.col["volume_fraction"][0]), "p0": float(c.col["pressure"][0]),
            "C0": float(c.col["coordination"][0]),
            "relax_end_t": float(data["t"][last]) if last is not None else None,
            "relax_kinetic_ratio": float(data["e_kin"][last] / el[last]) if last is not None and el[last] > 0 else None,
            "relax_unbalanced": float(data["unbalanced_force"][last]) if last is not None else None,
            "max_inertial_number": float(np.max(c.col["inertial_number"]))}


def _anisotropy(c):
    s, load, unload = {}, c.load, c.unload
    for key in ("s_dev", "f_dev"):
        x90, xmax, top = stats.peak90(c.strain[load], c.col[key][load], c.h)
        jraw = int(np.argmax(c.col[key][load]))
        s.update({key + "_peak": top, key + "_peak_strain": xmax, key + "_peak90_strain": x90,
                  key + "_peak_raw": float(c.col[key][load][jraw]), key + "_peak_raw_strain": float(c.strain[load][jraw]),
                  key + "_tau0.5": c.at(key, 0.5), key + "_drop": top - c.at(key, 0.5)})
    s["f_dev_fall_fraction"] = 1.0 - s["f_dev_tau0.5"] / s["f_dev_peak"] if s["f_dev_peak"] > 0 else None
    for key in ("stress_axial", "fabric_axial", "fabric_axial_norm", "s_dev_signed", "f_dev_signed"):
        for x in (0.0, 0.5, 1.0):
            s["%s_tau%g" % (key, x)] = c.at(key, x)
    # zero crossings of the smoothed signed measures on unloading
    top_strain = float(np.max(c.strain[unload])) if unload.any() else math.nan
    for key in ("stress_axial", "fabric_axial", "fabric_axial_norm"):
        hit = axial.first_down_crossing(c.sm[key][unload], c.tau[unload], c.strain[unload])
        s[key + "_cross_tau"] = hit[0] if hit else None
        s[key + "_cross_strain"] = hit[1] if hit else None
        s[key + "_cross_after_reversal"] = (top_strain - hit[1]) if hit else None
    g = np.asarray(stats.on_grid(c.tau, c.col["s_dev"], GRID))[GRID <= 0.5]
    s["s_dev_roughness"] = float(np.sqrt(np.nanmean(np.diff(g, 2) ** 2)))
    # the late rise of F_dev is measured by the report, at the minimum of the ensemble mean
    late = (c.tau >= 0.3) & load
    s["f_dev_late_min"] = float(np.min(c.sm["f_dev"][late])) if late.any() else None
    return s


def _classes(c):
    s, avg = {}, c.avg
    sliding = c.col["phi_wsl"] + c.col["phi_ssl"]
    s["sliding_mean_loading"] = float(np.mean(sliding[c.load]))
    s["sliding_mean_cycle"] = float(np.mean(sliding))
    win_sl = avg["phi_wsl"] + avg["phi_ssl"]
    for x in (0.5, 1.0):
        j = c.row(x)
        s["sliding_window_tau%g" % x] = float(win_sl[j])
        for k in CLASSES:
            s["%s_window_tau%g" % (k, x)] = float(avg[k][j])
    for name, sel, end in (("loading", c.load, 0.5), ("unloading", c.unload, 1.0)):
        j = int(np.argmax(np.where(sel, win_sl, -1)))
        s["sliding_window_max_" + name] = float(win_sl[j])
        s["sliding_window_max_tau_" + name] = float(c.tau[j])
        s["sliding_window_decay_" + name] = s["sliding_window_tau%g" % end] / win_sl[j] if win_sl[j] > 0 else None
    for x in (0.05, 0.55):   # 0.05 in tau after the start of each branch
        s["phi_wsl_window_tau%g" % x] = float(avg["phi_wsl"][c.row(x)])
        s["phi_ssl_window_tau%g" % x] = float(avg["phi_ssl"][c.row(x)])
    s["early_weak_sliding_unload_minus_load"] = s["phi_wsl_window_tau0.55"] - s["phi_wsl_window_tau0.05"]
    return s


def _polar(ts):
    pol = {}
    for x in POLAR_TAUS:
        grp = ts.polar_at(x)
        if grp is not None:
            for k, f in harmonics.fit_group(grp).items():
                pol["%s_tau%g" % (k, x)] = {"a2": f.a2, "a4": f.a4}
    return pol


def overrides(ts):
    """The run's --set arguments (file attribute job_overrides) as {key: TOML value}."""
    text = ts.attrs.get("job_overrides", "")
    text = text.decode() if isinstance(text, bytes) else str(text)
    out = {}
    for line in text.splitlines():
        key, sep, value = line.partition("=")
        if sep:
            try:
                out[key.strip()] = tomllib.loads("v = " + value)["v"]
            except tomllib.TOMLDecodeError:   # a bare string, e.g. a path
                out[key.strip()] = value.strip()
    return out


def record(run, seed=None, series=None):
    """The record (a JSON-able dict) of one uniaxial cycle run. mu and the seed are the values
    the run used: a --set override if there is one (TimeSeries.mu reads only the job text, the
    snapshots and the presence of tangential springs, which cannot tell 0.01 from 0.1)."""
    ts = run if isinstance(run, TimeSeries) else TimeSeries(run)
    c = _Cycle(ts)
    sets = overrides(ts)
    mu = float(sets["contact.mu"]) if "contact.mu" in sets else ts.mu
    if seed is not None and "particles.seed" in sets and int(sets["particles.seed"]) != int(seed):
        raise ValueError("%s: run with particles.seed = %s, not %s" % (ts.path, sets["particles.seed"], seed))
    rec = {"seed": seed, "series": series, "run": ts.run_dir, "N": ts.particles, "mu": mu,
           "period": ts.period, "dt": ts.dt, "deform_rows": int(c.d.size), "smooth_half_rows": c.h,
           "row_spacing_tau": float(np.median(np.diff(c.tau))), "notes": list(ts.notes)}
    rec["curves"] = {k: stats.on_grid(c.tau, c.col[k], GRID).tolist() for k in CURVES}
    rec["curves_window"] = {k: stats.on_grid(c.tau, c.avg[k], GRID).tolist() for k in CLASSES}
    s = _preparation(ts, c)
    s.update(_anisotropy(c))
    s.update(_classes(c))
    rec["polar"] = _polar(ts)
    for k, v in rec["polar"].items():
        s["a2_" + k], s["a4_" + k] = v["a2"], v["a4"]
    rec["intermittency"] = {k: _intermittency(c.tau, c.t, c.col[k], CLASS_WINDOW_TAU) for k in CLASSES + ("e_kin",)}
    rec["scalars"] = {k: None if v is None else float(v) for k, v in s.items()}
    return jsonable(rec)


def jsonable(x):
    """NaN and infinities as None, numpy scalars as floats (strict JSON)."""
    if isinstance(x, dict):
        return {k: jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, np.integer):
        return int(x)
    return x
