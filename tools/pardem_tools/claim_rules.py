"""Per-realization measures for the claim table whose verdicts must be able to fail (issue 29).

Each function takes a record's curves (on ``ensemble.GRID``, tau 0 ... 1 in steps of 0.005) or its
scalars and returns one number per realization; the report turns the ensemble of these numbers
into a verdict with ``report.sign_verdict`` or ``report.band_verdict``. Thresholds are stated here,
before looking at the data:

- smoothing on the grid: a centred moving average of 2 h + 1 = 5 rows (``GRID_HALF`` = 2, the
  ensemble's SMOOTH_TAU = 0.02 in tau);
- noise of a curve: the rms of its residual about the smoothed curve, scaled to the standard
  deviation of white noise (the 5-row average takes 1/5 of it away: divide by sqrt(4/5));
- "rises to a maximum, then decreases": the smoothed drop from the maximum to tau = 0.5 exceeds
  ``NOISE_K`` = 3 noise standard deviations (a drop is >= 0 by construction, so the rule tests
  the excess, drop - 3 sigma, which a monotone or flat curve fails);
- "rises again towards tau = 0.5": F(0.5) - F(0.35), the paper's tau_r = 0.35, at a fixed place
  (a window minimum can pin the result to 0 at its edge);
- "very few slide": sliding fraction below ``FEW`` = 10 %;
- fluctuations of a contact fraction: its noise (as above) on each branch, loading and unloading
  apart (the reversal's kink is not noise), combined as one rms;
- F_dev / tr F (variant of the F_dev peak strain, issue 29 item 8): tr F grows by about 20 % over
  the first 6-8 % of strain, which moves the peak of F_dev itself; tr F = fabric_axial /
  fabric_axial_norm from the record's curves, the peak of the smoothed ratio on the grid;
- the change of a2 of P(theta) during loading from the fabric: for an axisymmetric
  P = a0 (1 + a2 P2(cos theta)), (F_zz - (F_xx + F_yy)/2) / tr F = a2 / 5, so
  a2(0.5) - a2(0.2) = 5 x the change of the smoothed fabric_axial_norm (0.2: past the F_dev peak).
"""
import math

import numpy as np

from . import stats
from .ensemble import GRID

GRID_HALF = 2
NOISE_K = 3.0
FEW = 0.10
TAU_RISE_FROM = 0.35
TAU_A2_FROM = 0.2


def _row(tau):
    return int(np.argmin(np.abs(GRID - tau)))


def _noise_rms(y, h=GRID_HALF):
    y = np.asarray(y, np.float64)
    r = y - stats.smooth(y, h)
    return float(np.sqrt(np.nanmean(r ** 2) / (1.0 - 1.0 / (2 * h + 1))))


def _loading(curve):
    return np.asarray(curve, np.float64)[GRID <= 0.5]


def drop_beyond_noise(curve):
    """max(smoothed) - smoothed(0.5) - NOISE_K x noise, over loading: > 0 when the curve rises to
    a maximum and then decreases by more than its own noise."""
    y = _loading(curve)
    sm = stats.smooth(y, GRID_HALF)
    return float(np.nanmax(sm) - sm[-1] - NOISE_K * _noise_rms(y))


def rise_towards(curve, tau_from=TAU_RISE_FROM, tau_to=0.5):
    """smoothed(tau_to) - smoothed(tau_from): > 0 when the curve rises between them."""
    sm = stats.smooth(_loading(curve), GRID_HALF)
    return float(sm[_row(tau_to)] - sm[_row(tau_from)])


def branch_noise(curve):
    """The noise of a curve, loading (tau <= 0.5) and unloading (tau > 0.5) apart, as one rms."""
    y = np.asarray(curve, np.float64)
    parts = [y[GRID <= 0.5], y[GRID > 0.5]]
    sq = [(_noise_rms(p) ** 2, p.size) for p in parts if p.size > 2 * GRID_HALF]
    return math.sqrt(sum(s * n for s, n in sq) / sum(n for _, n in sq)) if sq else math.nan


def a2_change(fabric_axial_norm, tau_from=TAU_A2_FROM, tau_to=0.5):
    """a2(tau_to) - a2(tau_from) of P(theta) from the smoothed normalised axial fabric (a2 = 5 x it)."""
    return 5.0 * rise_towards(fabric_axial_norm, tau_from, tau_to)


def peak_strain_over_trace(curves):
    """Deviatoric strain (%) of the smoothed maximum of F_dev / tr F over loading, on the grid."""
    f, a, n = (np.asarray(curves[k], np.float64)[GRID <= 0.5] for k in ("f_dev", "fabric_axial", "fabric_axial_norm"))
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = f * n / a   # F_dev / (fabric_axial / fabric_axial_norm)
    ok = np.isfinite(ratio)
    strain = 100.0 * np.asarray(curves["strain_dev"], np.float64)[GRID <= 0.5]
    return stats.peak90(strain[ok], ratio[ok], GRID_HALF)[1]


def peak_strain(curves):
    """The same for F_dev itself on the grid (the like-with-like reference of the variant)."""
    f = np.asarray(curves["f_dev"], np.float64)[GRID <= 0.5]
    return stats.peak90(100.0 * np.asarray(curves["strain_dev"], np.float64)[GRID <= 0.5], f, GRID_HALF)[1]


def reversal_lead(scalars):
    """Unloading strain at the stress's zero crossing minus at the fabric's (/ tr F), both since
    the reversal at tau = 0.5: > 0 when the fabric reverses before the stress."""
    s = scalars.get("stress_axial_cross_after_reversal")
    f = scalars.get("fabric_axial_norm_cross_after_reversal")
    return None if s is None or f is None else float(s - f)


def per_record(recs, fn, curve=None):
    """{seed: fn(record's curve)} (fn of the scalars when curve is None, of all curves when "*")."""
    def arg(r):
        return r["scalars"] if curve is None else (r["curves"] if curve == "*" else r["curves"][curve])
    return {s: fn(arg(r)) for s, r in recs.items()}
