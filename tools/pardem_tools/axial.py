"""Signed axial measures of stress and fabric, and the strains where they change sign on unloading.

The time series' S_dev and F_dev are magnitudes (sqrt(3 J2)), so a reversal of the anisotropy on
unloading shows as a V and its strain is hidden. The signed axial measures are linear in the
tensor, so they cross zero where the anisotropy turns from axial to lateral:

    stress_axial       = (sigma_zz - (sigma_xx + sigma_yy) / 2) / p
    fabric_axial       =  F_zz - (F_xx + F_yy) / 2                    (units of F: tr F ~ C v)
    fabric_axial_norm  = (F_zz - (F_xx + F_yy) / 2) / tr F

For axisymmetric tensors (sigma_xx = sigma_yy, no shear) stress_axial = s_dev_signed and
fabric_axial = f_dev_signed; they differ by the lateral (xx - yy) and shear parts.
``axial_measures`` works on the stored (n, 3, 3) tensors of a TimeSeries; ``crossings`` finds the
first + -> - change of each measure along the unloading branch (tau >= 0.5), linearly
interpolated in deviatoric strain and in tau.
"""
import numpy as np

MEASURES = ("stress_axial", "fabric_axial", "fabric_axial_norm")


def axial_part(m):
    """m_zz - (m_xx + m_yy) / 2 of (..., 3, 3)."""
    m = np.asarray(m, dtype=np.float64)
    return m[..., 2, 2] - 0.5 * (m[..., 0, 0] + m[..., 1, 1])


def axial_measures(stress, fabric):
    """dict of the three signed measures (NaN where p <= 0 or tr F = 0)."""
    stress, fabric = np.asarray(stress, np.float64), np.asarray(fabric, np.float64)
    p = np.trace(stress, axis1=-2, axis2=-1) / 3.0
    trf = np.trace(fabric, axis1=-2, axis2=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return {"stress_axial": np.where(p > 0, axial_part(stress) / np.where(p > 0, p, 1.0), np.nan),
                "fabric_axial": axial_part(fabric),
                "fabric_axial_norm": np.where(trf > 0, axial_part(fabric) / np.where(trf > 0, trf, 1.0), np.nan)}


def of_timeseries(ts):
    """The signed measures of every row of a TimeSeries."""
    return axial_measures(ts["stress"], ts["fabric"])


def first_down_crossing(y, *xs):
    """The first index pair (k, k+1) with y[k] > 0 >= y[k+1], and each x linearly interpolated at
    y = 0 there; None if y never goes from positive to non-positive. NaN rows are skipped."""
    y = np.asarray(y, dtype=np.float64)
    ok = np.flatnonzero(np.isfinite(y))
    for a, b in zip(ok[:-1], ok[1:]):
        if y[a] > 0 >= y[b]:
            w = y[a] / (y[a] - y[b])
            return tuple(float(x[a] + w * (x[b] - x[a])) for x in xs)
    return None


def crossings(ts, measures=None):
    """For each signed measure, where it first turns from positive (axial) to non-positive
    (lateral) on the unloading branch: {"tau", "strain_dev_percent", "strain_after_reversal_percent"}
    (the last: deviatoric strain unloaded since tau = 0.5), or None if it stays axial."""
    measures = of_timeseries(ts) if measures is None else measures
    rows = np.flatnonzero(ts.unloading)
    out = {}
    if rows.size < 2:
        return {k: None for k in measures}
    tau, strain = ts["tau"][rows], 100.0 * ts["strain_dev"][rows]
    top = float(np.max(strain))
    for key, values in measures.items():
        hit = first_down_crossing(values[rows], tau, strain)
        out[key] = None if hit is None else {"tau": hit[0], "strain_dev_percent": hit[1],
                                             "strain_after_reversal_percent": top - hit[1]}
    return out
