"""Low-order harmonic fit of a polar distribution (the paper's outlook):

    g(theta) ~ a0 (1 + a2 P2(cos theta) + a4 P4(cos theta)),

even Legendre terms only (every distribution is symmetric: each contact counts for n and -n).
a2 > 0 means more (contacts, force, mobilization) along the axial direction, a2 < 0 more in the
horizontal plane; a4 is the order-four anisotropy the paper mentions for friction.

The model is linear in c = (a0, a0 a2, a0 a4) and is solved by weighted least squares over the 18
bins. Choices, stated:
- model values are the *bin averages* over x = cos theta of P_l (closed-form integrals), because
  the engine's density is a bin average over x ("bin"); evaluating P_l at the bin centres
  ("centre") is the alternative. For mean f_n and mobilization (contact-weighted bin means) the
  x-average is the natural approximation, exact when g is constant across a bin's contacts.
- weights: each bin's solid angle (cos lo - cos hi), so the fit approximates least squares over
  the sphere (bins near the poles are small and count little); bins without contacts get weight 0
  (their mean values are undefined). Any other weights (e.g. 1/variance) may be passed.
"""
from dataclasses import dataclass

import numpy as np

from . import polar


@dataclass
class HarmonicFit:
    a0: float
    a2: float
    a4: float
    residual: float        # weighted rms of g - model (units of g)
    rel_residual: float    # residual / |a0|


def _p2(x):
    return 0.5 * (3.0 * x * x - 1.0)


def _p4(x):
    return (35.0 * x ** 4 - 30.0 * x * x + 3.0) / 8.0


def shape(a2, a4, cos_theta):
    """g / a0 = 1 + a2 P2 + a4 P4 at the given cos(theta) (point values, not bin averages)."""
    return 1.0 + a2 * _p2(cos_theta) + a4 * _p4(cos_theta)


def _int_p2(x):  # antiderivative of P2
    return 0.5 * (x ** 3 - x)


def _int_p4(x):  # antiderivative of P4
    return (7.0 * x ** 5 - 10.0 * x ** 3 + 3.0 * x) / 8.0


def basis(model="bin"):
    """(18, 3) design matrix: columns 1, P2, P4 per bin (bin averages over cos theta, or centres)."""
    if model == "centre":
        x = np.cos(polar.centres())
        return np.stack([np.ones_like(x), _p2(x), _p4(x)], axis=1)
    if model != "bin":
        raise ValueError("model must be 'bin' or 'centre', got %r" % model)
    lo, hi = polar.edges()
    xl, xh = np.cos(lo), np.cos(hi)   # xl > xh
    dx = polar.solid_angle()
    return np.stack([np.ones_like(dx), (_int_p2(xl) - _int_p2(xh)) / dx, (_int_p4(xl) - _int_p4(xh)) / dx], axis=1)


def model_values(a0, a2, a4, model="bin"):
    """The 18 bin values of a0 (1 + a2 P2 + a4 P4) (bin averages by default)."""
    return basis(model) @ np.array([a0, a0 * a2, a0 * a4])


def fit(values, weights=None, model="bin"):
    """Fit 18 bin values; ``weights`` default to the bins' solid angles. Returns HarmonicFit
    (a2, a4 are NaN when a0 = 0, e.g. the mobilization of a frictionless run)."""
    g = np.asarray(values, dtype=np.float64)
    w = polar.solid_angle() if weights is None else np.asarray(weights, dtype=np.float64)
    A = basis(model)
    sw = np.sqrt(w)
    c, *_ = np.linalg.lstsq(A * sw[:, None], g * sw, rcond=None)
    r = g - A @ c
    res = float(np.sqrt(np.sum(w * r * r) / np.sum(w))) if np.sum(w) > 0 else float("nan")
    a0 = float(c[0])
    if a0 == 0.0:
        return HarmonicFit(0.0, float("nan"), float("nan"), res, float("nan"))
    return HarmonicFit(a0, float(c[1] / a0), float(c[2] / a0), res, res / abs(a0))


def fit_group(group, model="bin"):
    """Fits of one polar group's distributions: {"density", "mean_fn", "mean_mobilization"}.
    Bins without contacts get weight 0."""
    w = polar.solid_angle() * (np.asarray(group.count) > 0)
    return {k: fit(getattr(group, k), w, model) for k in ("density", "mean_fn", "mean_mobilization")}
