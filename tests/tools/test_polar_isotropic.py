"""The polar binning (pardem_tools.polar, the engine's definition) of 200 000 isotropic random
unit normals is flat: P(theta) = 1/2 in every bin within 4 standard errors, and the chi-square of
the 9 independent bins (the rest mirror them) is consistent with 8 degrees of freedom. Also: the
density is normalised, symmetric, and normals on the axis or the equator land in the right bins.
(ctest tools_polar_isotropic)"""
import numpy as np

from pardem_tools import polar


def test_isotropic_normals_give_a_flat_histogram():
    rng = np.random.default_rng(20130701)
    n = rng.normal(size=(200_000, 3))
    n /= np.linalg.norm(n, axis=1)[:, None]
    count = polar.counts(n[:, 2])
    assert count.sum() == 2 * len(n) and np.array_equal(count, count[::-1])
    dens = polar.density(count)
    err = polar.density_error(count)
    assert abs(np.sum(dens * polar.solid_angle()) - 1) < 1e-12
    pull = (dens - 0.5) / err
    print("P(theta):", np.round(dens, 4))
    print("pulls:", np.round(pull, 2))
    assert np.all(np.abs(pull) < 4), pull
    # chi-square on the independent half (bins 0..8): expected counts per pair of bins
    expected = len(n) * polar.solid_angle()[:9]           # N * 2 p_b, p_b = (cos lo - cos hi)/2
    chi2 = float(np.sum((count[:9] - expected) ** 2 / expected))
    print("chi2 = %.2f for 8 degrees of freedom" % chi2)
    assert chi2 < 26.1, chi2                              # p = 0.001 of chi2(8)


def test_axis_and_equator_bins():
    # the axis (n_z = +-1, clipped above 1) and the equator
    b = polar.bin_index(np.array([1.0, -1.0, 1.0 + 1e-15, 0.0, -0.0]))
    assert list(b) == [0, 17, 0, 9, 9], b
    assert np.allclose(polar.centres(), (np.arange(18) + 0.5) * np.pi / 18)
