"""The polar binning of contact normals, defined once (engine: compute_polar in
src/analysis/global_quantities.cpp; paper "Polar Representation").

theta = arccos(clip(n_z, -1, 1)) in [0, pi], 18 bins of 10 degrees; each contact is counted for
n and -n, i.e. in bins b and 17 - b, so every distribution is symmetric about 90 degrees.
P(theta_b) = (C_b / C_tot) / (cos lo_b - cos hi_b): isotropic = 1/2 and sum P (cos lo - cos hi) = 1.
Bin edges use math.cos (the C library's, like the engine) rather than numpy's SIMD versions.
"""
import math

import numpy as np

BINS = 18
WIDTH = math.pi / BINS


def edges():
    """(lo, hi): arrays of the bin edges in radians, lo_b = b * width, hi_b = (b + 1) * width."""
    lo = np.array([b * WIDTH for b in range(BINS)])
    hi = np.array([(b + 1) * WIDTH for b in range(BINS)])
    return lo, hi


def centres():
    """Bin centres (radians), as the engine's ``theta`` dataset."""
    lo, hi = edges()
    return 0.5 * (lo + hi)


def solid_angle():
    """cos lo - cos hi of each bin: the bin's share of the unit sphere times 2 (sums to 2)."""
    return np.array([math.cos(b * WIDTH) - math.cos((b + 1) * WIDTH) for b in range(BINS)])


def bin_index(nz):
    """Bin of theta = arccos(n_z) for each normal's z component (int array)."""
    theta = np.arccos(np.clip(np.asarray(nz, dtype=np.float64), -1.0, 1.0))
    b = (theta / WIDTH).astype(np.int64)
    return np.minimum(b, BINS - 1)


def both_bins(nz):
    """The two bins each contact is counted in (n and -n): an (M, 2) int array [b, 17 - b]."""
    b = bin_index(nz)
    return np.stack([b, BINS - 1 - b], axis=1)


def counts(nz):
    """Counts per bin of a set of normals, each counted for n and -n (sum = 2 M)."""
    return np.bincount(both_bins(nz).ravel(), minlength=BINS).astype(np.int64)


def density(count):
    """P(theta_b) = (C_b / C_tot) / (cos lo - cos hi) from counts (zeros if there are none)."""
    c = np.asarray(count, dtype=np.int64)
    total = int(c.sum())
    if total == 0:
        return np.zeros(BINS)
    return (c.astype(np.float64) / float(total)) / solid_angle()


def density_error(count):
    """Statistical (multinomial) standard error of ``density(count)`` for symmetric counts:
    C_b = k_b + k_{17-b} with M = C_tot/2 independent normals, each in the pair of bins with
    probability q = C_b / M, so var C_b = M q (1 - q)."""
    c = np.asarray(count, dtype=np.float64)
    m = c.sum() / 2.0
    if m == 0:
        return np.zeros(BINS)
    q = c / m
    return np.sqrt(m * q * (1.0 - q)) / (2.0 * m) / solid_angle()


def mirrored(theta, values):
    """A bin distribution on [0, pi] mirrored to a closed curve over [0, 2 pi) for polar plots
    (the azimuth is averaged out, so the plane picture is symmetric about the axial direction)."""
    theta = np.asarray(theta, dtype=np.float64)
    values = np.asarray(values, dtype=np.float64)
    t = np.concatenate([theta, 2.0 * np.pi - theta[::-1], theta[:1] + 2.0 * np.pi])
    v = np.concatenate([values, values[::-1], values[:1]])
    return t, v
