"""Exact, order-independent sums of float64 values.

Why: the engine sums stress, fabric and forces with a fixed-point accumulator
(src/core/exact_sum.cpp), so its numbers do not depend on the rank count. To compare with it, and to
make the Python recomputation give the same bits on 1 or 3 ranks, sums here are exact too.

How: every finite double is an integer multiple of 2^BASE (BASE = -1126: the smallest subnormal,
2^-1074, is 2^52 * 2^-1126 once numpy.frexp has split it into a 53-bit mantissa). A value
m * 2^e (|m| in [0.5, 1)) is the integer ldexp(m, 53) shifted left by e - 53 - BASE bits. Terms of
equal exponent are summed in int64 (in two halves of the mantissa so nothing can overflow), the
few per-exponent partial sums are shifted and added as Python integers. The result is an integer
"fixed" value in units of 2^BASE; ranks add their integers (exact, any order) and ``to_float``
rounds once, correctly (Python's int / int is correctly rounded), exactly like
ExactAccumulator::value(). (The engine truncates contributions below 2^-400; irrelevant for
physical values.)
"""
import numpy as np

BASE = -1126          # every finite double is an integer multiple of 2^BASE
_SCALE = 1 << -BASE
_SPLIT = 26           # mantissa halves: |high| < 2^27, 0 <= low < 2^26
_SHIFT_BITS = 12      # exponent shifts are in [0, 2097] < 2^12


def fixed_sums(values, groups, ngroups):
    """Exact sums of ``values`` per group, as Python ints in units of 2^BASE.

    values: float array (any shape); groups: int array of the same shape with entries in
    [0, ngroups). Returns a list of ``ngroups`` ints. Raises ValueError on non-finite values.
    """
    v = np.ascontiguousarray(values, dtype=np.float64).ravel()
    g = np.ascontiguousarray(groups, dtype=np.int64).ravel()
    if v.shape != g.shape:
        raise ValueError("values and groups differ in shape: %s vs %s" % (v.shape, g.shape))
    if not np.all(np.isfinite(v)):
        raise ValueError("non-finite value in an exact sum")
    out = [0] * ngroups
    keep = v != 0.0
    v, g = v[keep], g[keep]
    if v.size == 0:
        return out
    m, e = np.frexp(v)
    mant = np.ldexp(m, 53).astype(np.int64)                   # exact: |mant| < 2^53
    shift = e.astype(np.int64) - 53 - BASE                     # >= 0
    key = (g << _SHIFT_BITS) | shift
    order = np.argsort(key, kind="stable")
    key, mant = key[order], mant[order]
    starts = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
    high = np.add.reduceat(mant >> _SPLIT, starts)             # int64 sums, far from overflow
    low = np.add.reduceat(mant & ((1 << _SPLIT) - 1), starts)
    mask = (1 << _SHIFT_BITS) - 1
    for k, h, lo in zip(key[starts].tolist(), high.tolist(), low.tolist()):
        out[k >> _SHIFT_BITS] += ((h << _SPLIT) + lo) << (k & mask)
    return out


def column_sums(a):
    """Exact sums of each column of a 2-D array (n, k): a list of k fixed ints."""
    a = np.asarray(a, dtype=np.float64)
    if a.ndim == 1:
        a = a[:, None]
    groups = np.broadcast_to(np.arange(a.shape[1], dtype=np.int64), a.shape)
    return fixed_sums(a, groups, a.shape[1])


def allreduce(comm, fixed):
    """Element-wise sum of lists of fixed ints over the ranks of an mpi4py communicator (None:
    serial). Integer addition is exact, so the result does not depend on the rank count."""
    if comm is None or comm.size == 1:
        return list(fixed)
    parts = comm.allgather(list(fixed))
    return [sum(col) for col in zip(*parts)]


def to_float(fixed):
    """The double nearest to a fixed value (ties to even), like ExactAccumulator::value()."""
    return fixed / _SCALE


def exact_sum(values):
    """Correctly rounded sum of a float array (serial convenience)."""
    v = np.asarray(values, dtype=np.float64).ravel()
    return to_float(fixed_sums(v, np.zeros(v.shape, dtype=np.int64), 1)[0])
