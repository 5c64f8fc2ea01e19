"""The harmonic fit g ~ a0 (1 + a2 P2 + a4 P4) (pardem_tools.harmonics) recovers known
coefficients: exactly (to ~1e-12) from the noiseless bin values of both models, and within the
statistical error from multinomial samples of 50 000 contacts (400 realisations: the mean is
unbiased within 4 standard errors and single-fit errors match the scatter). (ctest tools_harmonics)"""
import numpy as np

from pardem_tools import harmonics, polar


def test_exact_coefficients():
    for model in ("bin", "centre"):
        for a0, a2, a4 in ((0.5, 0.3, -0.2), (1234.5, -0.45, 0.12), (0.7, 0.0, 0.0)):
            f = harmonics.fit(harmonics.model_values(a0, a2, a4, model), model=model)
            assert abs(f.a0 - a0) < 1e-12 * a0 and abs(f.a2 - a2) < 1e-12 and abs(f.a4 - a4) < 1e-12, (model, f)
            assert f.rel_residual < 1e-12
    # The bin-averaged density of a normalised distribution: sum P (cos lo - cos hi) = 1 for a0 = 1/2.
    assert abs(np.sum(harmonics.model_values(0.5, 0.4, 0.1) * polar.solid_angle()) - 1) < 1e-14
    # a0 = 0 (the mobilization of a frictionless run): NaN anisotropies, no crash.
    f = harmonics.fit(np.zeros(18))
    assert f.a0 == 0 and np.isnan(f.a2)


def test_multinomial_noise():
    # Contacts drawn over the 9 independent bins, then mirrored as the engine does.
    a2, a4, M = 0.3, -0.15, 50_000
    prob = harmonics.model_values(0.5, a2, a4) * polar.solid_angle()   # per bin, sums to 1
    half = prob[:9] * 2
    rng = np.random.default_rng(4)
    fits = []
    for _ in range(400):
        k = rng.multinomial(M, half / half.sum())
        count = np.concatenate([k, k[::-1]])
        fits.append(harmonics.fit(polar.density(count)))
    est = np.array([[f.a0, f.a2, f.a4] for f in fits])
    mean, std = est.mean(axis=0), est.std(axis=0, ddof=1)
    print("mean a0 a2 a4:", mean, "scatter:", std)
    assert np.all(np.abs(est[:, 0] - 0.5) < 1e-12)                    # normalisation fixes a0
    for j, true in ((1, a2), (2, a4)):
        assert abs(mean[j] - true) < 4 * std[j] / np.sqrt(len(est)), (j, mean[j], true)
        assert np.mean(np.abs(est[:, j] - true) < 4 * std[j]) > 0.99
        assert 0 < std[j] < 0.05
