"""Every verdict rule of the claim table can fail (issue 29): for each rule a synthetic ensemble
that must pass it and one that must fail it (pardem_tools.claim_rules, report verdicts)."""
import numpy as np

from pardem_tools import claim_rules as cr
from pardem_tools import report, stats
from pardem_tools.ensemble import GRID

RNG = np.random.default_rng(7)
LOAD = GRID <= 0.5


def ensemble(fn, noise=0.002, n=10):
    """n realizations of the curve fn(GRID) plus white noise."""
    return {s: {"curves": {"c": fn(GRID) + noise * RNG.standard_normal(GRID.size)}, "scalars": {}} for s in range(n)}


def verdict(recs, rule, side=+1):
    return report.sign_verdict([stats.describe(cr.per_record(recs, rule, "c").values())], side)


def hump(t):      # rises to a maximum at tau 0.25, falls by 0.1 at tau 0.5
    return 0.4 * np.exp(-((t - 0.25) / 0.18) ** 2)


def test_sign_and_band_verdicts_can_fail():
    up, down = stats.describe([1.0, 1.1, 0.9, 1.2, 1.05]), stats.describe([-1.0, -1.1, -0.9, -1.2, -1.05])
    mixed = stats.describe([1.0, -1.0, 0.5, -0.5, 0.1])
    assert report.sign_verdict([up]) == "reproduced" and report.sign_verdict([down]) == "not reproduced"
    assert report.sign_verdict([down], -1) == "reproduced" and report.sign_verdict([up], -1) == "not reproduced"
    assert report.sign_verdict([mixed]).startswith("undecided")
    assert report.sign_verdict([stats.describe([1.0, 2.0])]).startswith("undecided (n <")
    inside, outside = stats.describe([0.05, 0.051, 0.049, 0.05, 0.052]), stats.describe([0.2, 0.21, 0.19, 0.2, 0.22])
    assert report.band_verdict([inside], 0.0, cr.FEW) == "reproduced"
    assert report.band_verdict([outside], 0.0, cr.FEW) == "not reproduced"


def test_drop_beyond_noise():
    assert verdict(ensemble(hump), cr.drop_beyond_noise) == "reproduced"
    # monotone rise: the smoothed maximum is at tau 0.5, the drop is 0, below 3 noise sigma
    assert verdict(ensemble(lambda t: 0.4 * t), cr.drop_beyond_noise) == "not reproduced"
    # a plateau whose wiggle is the noise itself: the old rule (smoothed max - value at 0.5 > 0,
    # >= 0 by construction) passed it
    flat = ensemble(lambda t: 0.3 + 0 * t, noise=0.01)
    old = [np.max(stats.smooth(r["curves"]["c"][LOAD], 2)) - stats.smooth(r["curves"]["c"][LOAD], 2)[-1]
           for r in flat.values()]
    assert min(old) >= 0 and report.sign_verdict([stats.describe(old)]) == "reproduced"
    assert verdict(flat, cr.drop_beyond_noise) == "not reproduced"


def test_rise_towards_is_not_pinned_by_a_window_edge():
    assert verdict(ensemble(lambda t: 0.1 + 0.2 * np.clip(t - 0.35, 0, None)), cr.rise_towards) == "reproduced"
    falling = ensemble(lambda t: 0.2 - 0.2 * t)   # its window minimum is at tau 0.5: no rise
    assert verdict(falling, cr.rise_towards) == "not reproduced"


def test_fluctuations_of_a_fraction():
    quiet, loud = ensemble(lambda t: 0.2 + 0 * t, noise=0.005), ensemble(lambda t: 0.2 + 0 * t, noise=0.02)
    a = cr.per_record(loud, cr.branch_noise, "c")
    b = cr.per_record(quiet, cr.branch_noise, "c")
    assert report.sign_verdict([stats.paired(a, b)]) == "reproduced"
    assert report.sign_verdict([stats.paired(b, a)]) == "not reproduced"
    assert abs(np.mean(list(a.values())) - 0.02) < 0.002      # scaled to the white noise's sigma
    # the reversal's kink at tau 0.5 is not noise
    kink = ensemble(lambda t: 0.2 + 0.3 * np.abs(t - 0.5), noise=0.005)
    assert abs(np.mean(list(cr.per_record(kink, cr.branch_noise, "c").values())) - 0.005) < 0.001


def test_a2_change_from_the_fabric():
    towards_horizontal = ensemble(lambda t: 0.01 - 0.02 * np.clip(t - 0.2, 0, None), noise=0.0005)
    towards_vertical = ensemble(lambda t: 0.01 + 0.02 * np.clip(t - 0.2, 0, None), noise=0.0005)
    assert verdict(towards_horizontal, cr.a2_change, -1) == "reproduced"
    assert verdict(towards_vertical, cr.a2_change, -1) == "not reproduced"
    d = np.mean(list(cr.per_record(towards_horizontal, cr.a2_change, "c").values()))
    assert abs(d - 5 * (-0.02 * 0.3)) < 0.003


def test_reversal_order():
    def recs(stress, fabric):
        return {s: {"scalars": {"stress_axial_cross_after_reversal": stress + 0.01 * s,
                                "fabric_axial_norm_cross_after_reversal": fabric}} for s in range(6)}
    fabric_first = stats.describe(cr.per_record(recs(3.0, 2.0), cr.reversal_lead).values())
    stress_first = stats.describe(cr.per_record(recs(2.0, 3.0), cr.reversal_lead).values())
    assert report.sign_verdict([fabric_first]) == "reproduced"
    assert report.sign_verdict([stress_first]) == "not reproduced"
    assert cr.reversal_lead({"stress_axial_cross_after_reversal": None}) is None


def test_compare_sets_says_what_changed():
    from pardem_tools.claims import Row, compare_sets
    d = lambda m: {"n": 10, "mean": m, "ci": [m - 0.1, m + 0.1]}   # noqa: E731
    a = [Row("x grows", "", "", "reproduced", [("mu 0.1 - 0.01", d(1.0))]),
         Row("y falls", "", "", "reproduced", [("mu 0", d(-1.0))])]
    b = [Row("x grows", "", "", "undecided (interval contains 0)", [("mu 0.1 - 0.01", d(0.05))]),
         Row("y falls", "", "", "reproduced", [("mu 0", d(-2.0))])]
    out = compare_sets(a, b, "the other preparation")
    assert out[0].startswith("The other preparation, against the main claim set") and "1 of 2 verdicts" in out[0]
    assert out[1] == "- verdict changed: x grows: reproduced -> undecided (interval contains 0)"
    assert out[2] == "- no mean changed sign"
    c = [Row("x grows", "", "", "reproduced", [("mu 0.1 - 0.01", d(-1.0))]), a[1]]
    assert compare_sets(a, c, "c")[2].startswith("- sign changed: x grows (mu 0.1 - 0.01): 1 [0.9, 1.1]")
    assert compare_sets(a, a, "a")[1:] == ["- no verdict changed", "- no mean changed sign"]


def test_report_regenerates_the_committed_table(src, scratch):
    """tools/pardem-ensemble report from the committed records (copied, so nothing in the checkout
    is written) reproduces docs/reproduction.md and docs/ensemble/summary.json byte for byte, twice."""
    import os
    import shutil
    import subprocess
    work = os.path.join(scratch, "report")
    shutil.rmtree(work, ignore_errors=True)
    shutil.copytree(os.path.join(src, "docs", "ensemble", "records"), os.path.join(work, "records"))
    repro = os.path.join(work, "reproduction.md")
    shutil.copy(os.path.join(src, "docs", "reproduction.md"), repro)
    for _ in range(2):
        r = subprocess.run(["/usr/bin/python3", os.path.join(src, "tools", "pardem-ensemble"), "--work", work, "report",
                            "--figures", os.path.join(work, "figures"), "--reproduction", repro],
                           capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        assert open(repro, "rb").read() == open(os.path.join(src, "docs", "reproduction.md"), "rb").read()
        assert open(os.path.join(work, "summary.json"), "rb").read() == \
            open(os.path.join(src, "docs", "ensemble", "summary.json"), "rb").read()


def test_peak_strain_over_the_trace():
    """F_dev = tr F x g(strain): the ratio peaks where g does, F_dev itself later when tr F grows."""
    strain = 0.2 * GRID
    g = np.exp(-((strain - 0.05) / 0.03) ** 2)
    tr = 5.0 * (1 + 3.0 * strain)
    curves = {"strain_dev": strain, "f_dev": tr * g, "fabric_axial": 0.01 * tr * (1 + GRID),
              "fabric_axial_norm": 0.01 * (1 + GRID)}
    assert abs(cr.peak_strain_over_trace(curves) - 5.0) <= 0.1 + 1e-9
    assert cr.peak_strain(curves) > 5.1
    good = {s: {"curves": curves, "scalars": {}} for s in range(6)}
    d = stats.describe(cr.per_record(good, cr.peak_strain_over_trace, "*").values())
    assert report.band_verdict([d], 4.0, 6.0) == "reproduced"
    late = dict(curves, f_dev=tr * np.exp(-((strain - 0.08) / 0.03) ** 2))
    d = stats.describe(cr.per_record({s: {"curves": late} for s in range(6)}, cr.peak_strain_over_trace, "*").values())
    assert report.band_verdict([d], 4.0, 6.0) == "not reproduced"
