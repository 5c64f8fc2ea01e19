"""The fits of tools/pardem-jamming (docs/jamming.md): power laws in log-log, the power law with a
free origin, y = A (phi - phi_J)^alpha with phi_J fitted too, and the zero of a straight line
through p(phi). Least squares in log y: the points are exact minima, so their scatter about a power
law is the model's (corrections to scaling, one packing's fluctuations), relative, not a
measurement noise of fixed size."""
import math

import numpy as np


def fit_power(x, y):
    """y = A x^b by least squares in log-log: (b, standard error of b, A)."""
    lx, ly = np.log(np.asarray(x)), np.log(np.asarray(y))
    A = np.vstack([lx, np.ones_like(lx)]).T
    coef = np.linalg.lstsq(A, ly, rcond=None)[0]
    n = len(lx)
    resid = ly - A @ coef
    s2 = float(resid @ resid) / max(n - 2, 1)
    cov = s2 * np.linalg.inv(A.T @ A)
    return float(coef[0]), float(math.sqrt(cov[0, 0])), float(math.exp(coef[1]))


def t_quantile(q, dof):
    """The q quantile (q > 1/2) of Student's t with dof degrees of freedom: the density integrated
    numerically (Simpson) and the upper limit bisected; numpy only."""
    c = math.exp(math.lgamma((dof + 1) / 2) - math.lgamma(dof / 2)) / math.sqrt(dof * math.pi)

    def cdf(x):
        t = np.linspace(0.0, x, 2001)
        f = c * (1 + t * t / dof) ** (-(dof + 1) / 2)
        return 0.5 + (t[1] - t[0]) / 3 * (f[0] + f[-1] + 4 * f[1:-1:2].sum() + 2 * f[2:-1:2].sum())

    lo, hi = 0.0, 1e3
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if cdf(mid) < q else (lo, mid)
    return 0.5 * (lo + hi)


def _profile(phi, ly, phi_j):
    """For a fixed phi_J, log y = log A + alpha log(phi - phi_J) is linear: (sum of squares, log A, alpha)."""
    X = np.vstack([np.ones_like(phi), np.log(phi - phi_j)]).T
    c = np.linalg.lstsq(X, ly, rcond=None)[0]
    r = ly - X @ c
    return float(r @ r), float(c[0]), float(c[1])


def _minimise(f, a, b, iterations=100):
    """Golden-section search of f on [a, b] (the profile is smooth and, on the bracket the grid found, unimodal)."""
    g = (math.sqrt(5) - 1) / 2
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = f(c), f(d)
    for _ in range(iterations):
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = f(d)
    return 0.5 * (a + b)


def fit_power_free(phi, y, level=0.6827):
    """y = A (phi - phi_J)^alpha with A, phi_J and alpha free, by least squares in log y. phi_J is
    found on its profile (for each phi_J the other two are a linear fit), searched in
    u = log(min(phi) - phi_J) from 1e-9 to 1 below the smallest phi. Returns a dict: the three
    parameters, their standard errors from the Jacobian (s^2 (J^T J)^-1, s^2 = SS / (n - 3)), and
    the profile-likelihood interval of phi_J at `level` (SS(phi_J) <= SS_min (1 + t^2 / (n - 3)),
    t the Student quantile: asymmetric, as phi_J is bounded by the smallest phi)."""
    phi, ly = np.asarray(phi, dtype=float), np.log(np.asarray(y, dtype=float))
    n, top = len(phi), float(phi.min())
    if n < 3:
        raise ValueError("three parameters need at least three points")
    ss = lambda u: _profile(phi, ly, top - math.exp(u))[0]  # noqa: E731
    grid = np.linspace(math.log(1e-9), 0.0, 400)
    k = int(np.argmin([ss(u) for u in grid]))
    u = _minimise(ss, grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)])
    phi_j = top - math.exp(u)
    s_min, la, alpha = _profile(phi, ly, phi_j)
    out = {"A": math.exp(la), "phi_J": phi_j, "alpha": alpha, "ss": s_min, "points": n, "dof": n - 3,
           "at_bound": k in (0, len(grid) - 1)}
    x = phi - phi_j
    J = np.vstack([np.ones(n), np.log(x), -alpha / x]).T  # d(model)/d(log A, alpha, phi_J)
    if n > 3:
        cov = s_min / (n - 3) * np.linalg.inv(J.T @ J)
        se = np.sqrt(np.diag(cov))
        out.update(A_se=out["A"] * float(se[0]), alpha_se=float(se[1]), phi_J_se=float(se[2]))
        t = t_quantile(0.5 + level / 2, n - 3)
        cut = s_min * (1 + t * t / (n - 3))
        out["phi_J_interval"] = [_crossing(ss, u, grid[-1], cut, top), _crossing(ss, u, grid[0], cut, top)]
    return out


def _crossing(ss, u0, u1, cut, top):
    """The phi_J where the profile, rising from its minimum at u0 towards u1, crosses `cut` (bisection
    in u); the bound itself when it never does."""
    if ss(u1) <= cut:
        return top - math.exp(u1)
    for _ in range(80):
        mid = 0.5 * (u0 + u1)
        u0, u1 = (mid, u1) if ss(mid) <= cut else (u0, mid)
    return top - math.exp(0.5 * (u0 + u1))


def linear_zero(points):
    """The zero of a straight line through p(phi) (the decompression's second estimate of phi_J):
    dict phi_J, its standard error (delta method), points, slope; None below 3 points."""
    if len(points) < 3:
        return None
    x = np.array([s["volume_fraction"] for s in points])
    y = np.array([s["pressure"] for s in points])
    A = np.vstack([x, np.ones_like(x)]).T
    slope, icpt = np.linalg.lstsq(A, y, rcond=None)[0]
    s2 = float(np.sum((y - A @ [slope, icpt]) ** 2)) / max(len(x) - 2, 1)
    cov = s2 * np.linalg.inv(A.T @ A)
    g = np.array([icpt / slope ** 2, -1.0 / slope])
    return {"phi_J": float(-icpt / slope), "se": float(math.sqrt(g @ cov @ g)), "points": len(points),
            "slope": float(slope)}
