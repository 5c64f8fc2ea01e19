"""tools/pardem-figures and tools/pardem-summary on the fixture runs (make_runs.py): every figure
is written (non-trivial PNGs), missing inputs skip a figure with a note instead of failing, and the
summary reports sane physics (v0 ~ 0.66, fractions summing to 1, mu = 0 all sliding, ...).
(ctest tools_figures_summary: --scratch is the fixture's directory)"""
import json
import math
import os
import shutil

import pytest


@pytest.fixture(scope="module")
def runs(scratch):
    out = os.path.join(scratch, "figures")
    shutil.rmtree(out, ignore_errors=True)
    return (out, {mu: os.path.join(scratch, "uniaxial-mu%s" % mu) for mu in ("0", "0.1")},
            {mu: os.path.join(scratch, "isotropic-mu%s" % mu) for mu in ("0", "0.1")})


def test_all_figures(runs, tool):
    out, run, iso = runs
    tool("pardem-figures", "--run", "0=" + run["0"], "--run", "0.1=" + run["0.1"],
         "--isotropic", "0=" + iso["0"], "--isotropic", "0.1=" + iso["0.1"], "-o", out)
    names = ["fig1_sdev.png", "fig2_fdev.png", "fig3_fractions.png", "fig4_polar.png", "extra_p_C_vs_v.png",
             "extra_harmonics.png"]
    for n in names:
        p = os.path.join(out, n)
        assert os.path.exists(p) and os.path.getsize(p) > 20000, (n, os.path.getsize(p) if os.path.exists(p) else None)
        with open(p, "rb") as f:
            assert f.read(8) == b"\x89PNG\r\n\x1a\n", n


def test_missing_inputs_skip_figures(runs, tool):
    # no isotropic runs, and a run without polar groups or deform rows -> notes
    out, run, iso = runs
    text = tool("pardem-figures", "--run", "0.1=" + run["0.1"], "-o", os.path.join(out, "partial")).stdout
    assert "note: extra_p_C_vs_v skipped" in text, text
    assert os.path.exists(os.path.join(out, "partial", "fig4_polar.png"))
    text = tool("pardem-figures", "--run", "0=" + iso["0"], "-o", os.path.join(out, "none")).stdout
    assert "figures 1-3 skipped" in text and "fig4_polar and extra_harmonics skipped" in text, text


def test_summary(runs, tool):
    _, run, iso = runs
    text = tool("pardem-summary", run["0.1"], run["0"], iso["0"]).stdout
    assert "S_dev peak" in text and "F_dev peak" in text
    s01, s0, si = json.loads(tool("pardem-summary", "--json", run["0.1"], run["0"], iso["0"]).stdout)
    for s, mu in ((s01, 0.1), (s0, 0.0)):
        assert s["N"] == 600 and s["mu"] == mu, (s["N"], s["mu"])
        assert abs(s["period"] - 200) < 1e-6 and abs(s["v0"] - 0.66) < 0.01 and abs(s["v_max"] - 0.82) < 1e-3, s
        assert 0 < s["max_inertial_number"] < 0.1
        fr = s["fractions_tau0.5"]
        assert abs(sum(fr.values()) - 1) < 1e-12, fr
        pk = s["s_dev_peak"]
        assert 0 < pk["value"] < 1 and 0 < pk["tau"] <= 0.5 and abs(pk["strain_dev_percent"] - 100 * (1 - 0.66 / 0.82) * (1 - math.cos(2 * math.pi * pk["tau"])) / 2) < 0.1
        assert 0 < s["f_dev_peak"]["value"] < 1
        assert s["tau0.5"]["C"] > s["tau0"]["C"] > 4 and s["tau0.5"]["p"] > s["tau0"]["p"] > 0
        assert abs(s["tau1"]["volume_fraction"] - s["v0"]) < 1e-3
        assert s["f_dev_rise"] is not None and isinstance(s["f_dev_rise"]["rises"], bool)
    # mu = 0: every contact slides; mu = 0.1: most contacts stick at tau = 0.5 (the paper: ~54 % weak,
    # ~46 % strong sticking).
    assert s0["fractions_tau0.5"]["phi_wst"] == 0 and s0["fractions_tau0.5"]["phi_sst"] == 0
    assert s0["sliding_max"]["value"] == 1
    f01 = s01["fractions_tau0.5"]
    assert f01["phi_wst"] + f01["phi_sst"] > 0.8, f01
    # The mu = 0 branch's job file says mu = 0.1: the override is detected from the data and noted.
    assert any("contact.mu" in n for n in s0["notes"]), s0["notes"]
    # A run without deform rows (isotropic loading) still summarizes.
    assert si["deform_rows"] == 0 and si["v0"] is None and si["N"] == 600 and si["mu"] == 0
