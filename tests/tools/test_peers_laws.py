"""tools/bench/peers_laws.py, the contact laws of the peer benchmark: the inverse of LAMMPS's tsuji
polynomial, the mappings and refusals, and two spheres in each peer (lmp and liggghts, installed by
tools/install-deps) against pardem-mpi's formulas (tools/bench/peers_law_check.py). ctest
tools_peers_laws puts tools/bench on PYTHONPATH; by hand:
PYTHONPATH=tools/bench /usr/bin/python3 -m pytest tests/tools/test_peers_laws.py"""
import math
import os
import shutil
from pathlib import Path

import pytest

SOURCE = Path(__file__).resolve().parents[2]

import peers_law_check  # noqa: E402
from peers_laws import hertz_lammps, pair_lines, tsuji_alpha, tsuji_input, unsupported  # noqa: E402
from peers_scene import load_scene  # noqa: E402


def scene(job, **contact):
    s = load_scene(SOURCE / "jobs" / job, 2, 1)
    s.job = dict(s.job, contact=dict(s.contact, **contact))
    return s


@pytest.mark.parametrize("alpha", [0.00031, 0.0071534, 0.05, 0.48, 1.2])
def test_tsuji_input_inverts_the_polynomial(alpha):
    assert tsuji_alpha(tsuji_input(alpha)) == pytest.approx(alpha, rel=1e-11)


def test_tsuji_input_out_of_range():
    with pytest.raises(ValueError):
        tsuji_input(1.3)  # e ~ 0.1: alpha = 1.32 > alpha(0)
    assert "cannot be given" in unsupported(scene("hertz-uniaxial.toml", restitution=0.05),
                                            "lammps-granular")


def test_hertz_mapping():
    s = scene("hertz-uniaxial.toml")
    d = hertz_lammps(s)
    beta = math.log(0.99) / math.sqrt(math.log(0.99) ** 2 + math.pi ** 2)
    assert d["damping"] == "tsuji" and d["alpha"] == pytest.approx(-math.sqrt(5) * beta, rel=1e-15)
    assert d["x_gamma_t"] == pytest.approx(math.sqrt(1.4 / 1.7), rel=1e-15)
    line = pair_lines(s, "lammps-granular")[-1]
    assert "hertz/material 1287000.0" in line and "tangential mindlin NULL" in line
    assert "damping tsuji" in line and "rolling" not in line
    assert any("coefficientRestitution peratomtypepair 1 0.99" in x for x in pair_lines(s, "liggghts"))
    no_damping = hertz_lammps(scene("hertz-uniaxial.toml", restitution=1.0))
    assert no_damping["damping"] == "velocity" and no_damping["coeff"] == 0.0


def test_refusals():
    hertz, rolling = scene("hertz-uniaxial.toml"), scene("rolling-uniaxial.toml")
    assert "linear law only" in unsupported(hertz, "lammps")
    assert "no rolling" in unsupported(rolling, "lammps")
    assert unsupported(rolling, "lammps-granular") == "" and unsupported(rolling, "liggghts") == ""
    assert "rolling sds 20000.0 20.0 0.1" in pair_lines(rolling, "lammps-granular")[-1]
    hertz_rolling = scene("hertz-uniaxial.toml", rolling_stiffness=1e4, rolling_friction=0.1)
    assert "not mapped" in unsupported(hertz_rolling, "liggghts")
    assert unsupported(hertz_rolling, "lammps-granular") == ""
    torsion = scene("rolling-uniaxial.toml", torsion_stiffness=1e4, torsion_friction=0.1)
    for flavor in ("lammps", "lammps-granular", "liggghts"):
        assert "torsion" in unsupported(torsion, flavor)
        with pytest.raises(ValueError):
            pair_lines(torsion, flavor)


@pytest.mark.parametrize("job,flavor", [("hertz-uniaxial.toml", "lammps-granular"),
                                        ("hertz-uniaxial.toml", "liggghts"),
                                        ("rolling-uniaxial.toml", "lammps-granular"),
                                        ("uniaxial.toml", "liggghts")])
def test_two_spheres(job, flavor, tmp_path):
    """Every mapped law is pardem-mpi's to rounding (sticking and sliding, an unlike and the mean
    pair, with and without spins), LAMMPS's with its contact velocity (the spins times the full
    radii, not a - delta / 2: a difference of the order delta / a, README)."""
    assert shutil.which("liggghts" if flavor == "liggghts" else "lmp"), \
        f"{flavor} is not installed: tools/install-deps installs lammps and liggghts"
    s = scene(job)
    for k, case in enumerate(peers_law_check.cases(1.0)):
        got = peers_law_check.peer_forces(s, flavor, case, tmp_path / str(k))
        want = peers_law_check.pardem_forces(s, case, full_radii=flavor != "liggghts")
        for g, w in zip(got, want):
            assert peers_law_check.rel(g, w) < 1e-10, (case["name"], g, w)
