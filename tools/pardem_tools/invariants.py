"""Invariants of the stress and fabric tensors, defined once for all tools.

p = tr(sigma)/3, sigma_dev = sqrt(3 J2) = sqrt(1.5 dev:dev) of the symmetric part, S_dev =
sigma_dev / p (0 when p <= 0), and the sign of m_zz - (m_xx + m_yy)/2 (physics.md section 5).

The floating-point operations follow src/analysis/global_quantities.cpp in the same order,
including Eigen's summation order of fixed-size reductions (``eigen_sum``), so the recomputed
values agree with the engine to the last bit, not only to round-off. Functions accept
one 3x3 matrix or a stack (..., 3, 3).
"""
import numpy as np


def _tree_sum(terms):
    n = len(terms)
    if n == 1:
        return terms[0]
    h = n // 2
    return _tree_sum(terms[:h]) + _tree_sum(terms[h:])


def eigen_strided_sum(terms):
    """Sum in the order of Eigen's scalar unrolled reduction (Redux.h, redux_novec_unroller), used
    for expressions without packet access such as a matrix diagonal: the list is split at
    len // 2 and the halves added recursively, e.g. x0 + (x1 + x2)."""
    return _tree_sum(list(terms))


def eigen_sum(terms):
    """Sum in the order of Eigen's vectorized reduction of a contiguous fixed-size expression
    (Matrix3d, Vector3d coefficients): for 3 or 9 doubles Eigen picks 2-lane packets (no larger
    packet divides the size, with SSE2 as with AVX-512), sums the packets as a tree, adds the two
    lanes, then the leftover coefficient: (x0 + x1) + x2 for 3 terms. Checked bit for bit against
    the engine's output (tests/tools)."""
    terms = list(terms)
    k = len(terms) // 2
    if k == 0:
        return _tree_sum(terms)
    res = _tree_sum(terms[0:2 * k:2]) + _tree_sum(terms[1:2 * k:2])
    return res + _tree_sum(terms[2 * k:]) if 2 * k != len(terms) else res


def trace(m):
    """Trace of (..., 3, 3) as Eigen's m.trace() sums a diagonal: m00 + (m11 + m22)."""
    m = np.asarray(m, dtype=np.float64)
    return eigen_strided_sum([m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]])


def pressure(stress):
    """p = tr(sigma) / 3 (compression positive)."""
    return trace(stress) / 3.0


def deviatoric_magnitude(m):
    """sqrt(3 J2) = sqrt(1.5 dev:dev) of the symmetric part of m (engine: deviatoric_magnitude)."""
    m = np.asarray(m, dtype=np.float64)
    sym = 0.5 * (m + np.swapaxes(m, -1, -2))
    p = trace(sym) / 3.0
    dev = sym - p[..., None, None] * np.eye(3) if np.ndim(p) else sym - p * np.eye(3)
    # Eigen sums the 9 coefficients in column-major storage order (dev is symmetric anyway).
    sq = [dev[..., a, b] * dev[..., a, b] for b in range(3) for a in range(3)]
    return np.sqrt(1.5 * eigen_sum(sq))


def deviatoric_sign(m):
    """sign(m_zz - (m_xx + m_yy) / 2): +1 for axial compression dominance, -1, or 0."""
    m = np.asarray(m, dtype=np.float64)
    return np.sign(m[..., 2, 2] - 0.5 * (m[..., 0, 0] + m[..., 1, 1]))


def stress_measures(stress):
    """dict pressure, stress_dev, s_dev, s_dev_signed of a stress tensor (or a stack)."""
    p = pressure(stress)
    sd = deviatoric_magnitude(stress)
    s_dev = np.where(p > 0, sd / np.where(p > 0, p, 1.0), 0.0)
    return {"pressure": p, "stress_dev": sd, "s_dev": s_dev,
            "s_dev_signed": s_dev * deviatoric_sign(stress)}


def fabric_measures(fabric):
    """dict f_dev, f_dev_signed of a fabric tensor (or a stack)."""
    fd = deviatoric_magnitude(fabric)
    return {"f_dev": fd, "f_dev_signed": fd * deviatoric_sign(fabric)}
