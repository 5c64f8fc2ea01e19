"""pardem_tools.exact: the fixed-point sums are exact (against fractions) for values over the
whole double range, independent of order and of how the values are split into parts (the way
ranks split the contacts), and round once, correctly. Also the contiguous blocks of snapshot.py
cover every row once, and eigen_sum has Eigen's order. (ctest tools_exact_sums)"""
from fractions import Fraction

import numpy as np
import pytest

from pardem_tools import exact, invariants
from pardem_tools.snapshot import block_range


@pytest.fixture(scope="module")
def values():
    rng = np.random.default_rng(7)
    x = rng.normal(size=20_000) * 10.0 ** rng.integers(-300, 300, 20_000)
    x = np.concatenate([x, [5e-324, -5e-324, 1.7e308, -1.7e308, 2.2e-308, 0.0, -0.0]])
    return rng, x, rng.integers(0, 5, len(x))


def test_sums_are_exact_in_any_order_and_split(values):
    rng, x, groups = values
    ref = sum(Fraction(float(v)) for v in x)
    sums = exact.fixed_sums(x, groups, 5)
    for g in range(5):
        assert exact.to_float(sums[g]) == float(sum(Fraction(float(v)) for v in x[groups == g])), g
    assert exact.exact_sum(x) == float(ref)
    assert exact.exact_sum(x[::-1]) == exact.exact_sum(rng.permutation(x)) == float(ref)
    # Parts (as ranks would hold them) add up to the same integers.
    for parts in (1, 2, 3, 7):
        total = [0] * 5
        for p in range(parts):
            b, e = block_range(len(x), parts, p)
            total = [t + s for t, s in zip(total, exact.fixed_sums(x[b:e], groups[b:e], 5))]
        assert total == sums, parts


def test_rounding_nan_blocks_and_eigen_order():
    assert exact.exact_sum([0.1] * 10) == 1.0 and exact.exact_sum([1e16, 1.0, -1e16]) == 1.0
    assert exact.column_sums(np.array([[1.0, 2.0], [3.0, 4.0]])) == [4 << 1126, 6 << 1126]
    with pytest.raises(ValueError):
        exact.exact_sum([1.0, float("nan")])
    for n, size in ((0, 3), (10, 3), (11, 4), (5, 8)):
        rows = [block_range(n, size, r) for r in range(size)]
        assert rows[0][0] == 0 and rows[-1][1] == n and all(rows[k][1] == rows[k + 1][0] for k in range(size - 1))
    assert invariants.eigen_sum([1e16, 1.0, -1e16]) == (1e16 + 1.0) - 1e16
    assert invariants.eigen_strided_sum([1e16, 1.0, -1e16]) == 1e16 + (1.0 - 1e16)
