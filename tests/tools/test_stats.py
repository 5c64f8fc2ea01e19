"""tools/pardem_tools/stats.py and axial.py on synthetic data with known answers:
- mean and standard error of constructed realizations; curves on a common grid;
- the smoothed 90 %-of-maximum location of a known curve (with noise, averaged over seeds);
- percentile bootstrap: the 95 % interval of the mean covers the true mean in about 95 % of
  400 normal samples of 20 (between 90 and 99 %), and shrinks like 1/sqrt(n);
- paired differences: a seed effect 100 times the noise cancels in the pairs and not without;
- integrated autocorrelation time of AR(1) series, (1 + phi) / (1 - phi), within 10 %; 1 for
  white noise; the window-averaged series of a window of w rows has tau_int near w;
- signed axial measures and their zero crossing on tensors with a known sign change.
(ctest tools_stats)"""
import math

import numpy as np
import pytest

from pardem_tools import axial, stats


@pytest.fixture(scope="module")
def rng():
    """One generator for the module, drawn in the order of the tests (as the script did)."""
    return np.random.default_rng(7)


def test_mean_sem_and_grid():
    Y = np.array([[1.0, 2.0, np.nan], [3.0, 4.0, 5.0], [5.0, 9.0, 7.0]])
    m, s, n = stats.mean_sem(Y)
    assert np.allclose(m, [3.0, 5.0, 6.0]) and list(n) == [3, 3, 2]
    assert np.allclose(s, [2.0 / math.sqrt(3), math.sqrt(13) / math.sqrt(3), math.sqrt(2) / math.sqrt(2)]), s
    # on_grid: duplicate x keeps the last row, outside is NaN
    g = stats.on_grid([0.0, 0.5, 0.5, 1.0], [0.0, 1.0, 3.0, 4.0], [0.25, 0.5, 0.75, 1.5])
    assert np.allclose(g[:3], [1.5, 3.0, 3.5]) and np.isnan(g[3]), g


def test_peak90(rng):
    # smooth keeps lines straight; peak90 of y = x exp(1 - x) on [0, 4]: max 1 at x = 1, the
    # 90 % level first at the root of x exp(1 - x) = 0.9 below 1
    x = np.linspace(0, 4, 2001)
    assert np.allclose(stats.smooth(3 * x + 1, 25), 3 * x + 1)
    y = x * np.exp(1 - x)
    lo, hi = 0.0, 1.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if mid * math.exp(1 - mid) < 0.9 else (lo, mid)
    x90_true = 0.5 * (lo + hi)
    x90, xmax, top = stats.peak90(x, y, 0)
    assert abs(x90 - x90_true) < 1e-5 and abs(xmax - 1) < 2e-3 and abs(top - 1) < 1e-6, (x90, xmax, top)
    noisy = [stats.peak90(x, y + rng.normal(0, 0.05, x.size), 40)[0] for _ in range(40)]
    raw = [x[np.argmax(y + rng.normal(0, 0.05, x.size))] for _ in range(40)]
    assert abs(np.mean(noisy) - x90_true) < 0.01, (np.mean(noisy), x90_true)
    assert np.std(noisy) < 0.3 * np.std(raw), (np.std(noisy), np.std(raw))   # robust against noise
    print("peak90: %.4f (exact %.4f); noisy: %.4f +- %.4f, raw argmax spread %.3f"
          % (x90, x90_true, np.mean(noisy), np.std(noisy), np.std(raw)))


def test_bootstrap(rng):
    covered = 0
    for k in range(400):
        smp = rng.normal(2.0, 1.0, 20)
        lo, hi = stats.bootstrap_ci(smp, n_boot=2000, seed=k)
        covered += lo <= 2.0 <= hi
    assert 0.90 <= covered / 400 <= 0.99, covered
    w20 = np.diff(stats.bootstrap_ci(rng.normal(0, 1, 20)))[0]
    w320 = np.diff(stats.bootstrap_ci(rng.normal(0, 1, 320)))[0]
    assert 3.0 < w20 / w320 < 5.5, w20 / w320
    d = stats.describe([1.0, 2.0, 3.0, None])
    assert d["n"] == 3 and d["mean"] == 2.0 and abs(d["sem"] - 1 / math.sqrt(3)) < 1e-12
    print("bootstrap: 95 %% interval covers the mean in %d of 400 samples" % covered)


def test_paired(rng):
    seed_effect = {s: rng.normal(0, 1.0) for s in range(12)}
    a = {s: 1.0 + v + rng.normal(0, 0.01) for s, v in seed_effect.items()}
    b = {s: v + rng.normal(0, 0.01) for s, v in seed_effect.items() if s != 3}
    p = stats.paired(a, b)
    assert p["n"] == 11 and 3 not in p["seeds"]
    assert abs(p["mean"] - 1.0) < 0.02 and p["ci"][0] < 1.0 < p["ci"][1] and p["ci"][1] - p["ci"][0] < 0.03, p
    unpaired = stats.describe(list(a.values()))["sem"] ** 2 + stats.describe(list(b.values()))["sem"] ** 2
    assert p["sem"] < 0.05 * math.sqrt(unpaired)
    print("paired: difference %.4f [%.4f, %.4f] (unpaired sem %.3f)" % (p["mean"], *p["ci"], math.sqrt(unpaired)))


def test_autocorrelation_times(rng):
    for phi in (0.0, 0.5, 0.9):
        e = rng.normal(0, 1, 200000)
        z = np.empty_like(e)
        z[0] = e[0]
        for i in range(1, e.size):
            z[i] = phi * z[i - 1] + e[i]
        t, M = stats.integrated_time(z)
        exact = (1 + phi) / (1 - phi)
        assert abs(t - exact) < 0.1 * exact, (phi, t, exact)
        print("AR(1) phi = %.1f: tau_int %.2f (exact %.2f, window %d)" % (phi, t, exact, M))
    tt = np.arange(100000, dtype=float)
    avg = stats.moving_average(tt, rng.normal(0, 1, tt.size), 20.0)  # 21 rows
    t, _ = stats.integrated_time(avg)
    assert 15 < t < 27, t
    assert np.allclose(stats.moving_average(tt[:50], 2 * tt[:50], 4.0)[5:45], 2 * tt[5:45])


def test_axial_measures():
    # sigma = p I + q (e_z e_z - (e_x e_x + e_y e_y) / 2), q from + to -
    q = np.linspace(1.0, -1.0, 11)
    p0 = 2.0
    S = np.zeros((11, 3, 3))
    S[:, 0, 0] = S[:, 1, 1] = p0 - q / 2
    S[:, 2, 2] = p0 + q
    F = S.copy()
    ms = axial.axial_measures(S, F)
    assert np.allclose(ms["stress_axial"], 1.5 * q / p0) and np.allclose(ms["fabric_axial"], 1.5 * q)
    assert np.allclose(ms["fabric_axial_norm"], 1.5 * q / (3 * p0))
    hit = axial.first_down_crossing(ms["stress_axial"], np.arange(11.0))
    assert abs(hit[0] - 5.0) < 1e-12, hit
    assert axial.first_down_crossing(np.ones(5), np.arange(5.0)) is None
