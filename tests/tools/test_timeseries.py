"""pardem_tools.timeseries.TimeSeries, the one reader of timeseries.h5, on a small file written
here: datasets as numpy arrays, attributes, polar groups, row selections; ts.frame() and
ts.polar_frame() as pandas DataFrames (vectors and tensors as one column per component), or a
clear ImportError without pandas; the stress-control columns (rows and phases of the servo,
q/p, the volumetric strain, also computed for files without them) and quicklook's triaxial
figure. And no tool opens a time series with h5py itself. (ctest tools_timeseries)"""
import os
import re
import sys

import h5py
import numpy as np
import pytest

from pardem_tools.timeseries import TimeSeries

JOB = 'job = {name = "t"}\n[[phase]]\nname = "relax"\nkind = "relax"\n[[phase]]\nname = "load"\nkind = "deform"\n'


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    d = tmp_path_factory.mktemp("run")
    n = 5
    with h5py.File(d / "timeseries.h5", "w") as f:
        f["step"] = np.arange(n) * 10
        f["t"] = np.arange(n) * 0.5
        f["phase"] = np.array([0, 0, 1, 1, 1])
        f["tau"] = np.array([np.nan, np.nan, 0.0, 0.25, 0.5])
        f["contacts"] = np.array([0, 3, 6, 6, 9])
        f["coordination"] = np.array([0.0, 1.0, 2.0, 2.0, 3.0])
        f["box"] = np.arange(3 * n, dtype=float).reshape(n, 3)
        f["stress"] = np.arange(9 * n, dtype=float).reshape(n, 3, 3)
        f.attrs["dt"] = 0.05
        f.attrs["job_text"] = JOB
        for k, tau in enumerate((0.0, 0.5)):
            g = f.create_group("polar/%03d" % k)
            g.attrs.update(tau=tau, step=20 + 20 * k, t=1.0 + k, phase=1)
            g["theta"] = np.arange(18.0)
            g["count"] = np.full(18, 2 * k)
            for q in ("density", "mean_fn", "mean_mobilization"):
                g[q] = np.full(18, 0.5 + k)
    return d


def test_arrays_attributes_and_rows(run):
    ts = TimeSeries(str(run))
    assert ts.path == os.path.join(str(run), "timeseries.h5") and len(ts) == 5 and "stress" in ts
    assert ts["stress"].shape == (5, 3, 3) and ts.dt == 0.05 and ts.phases[1]["kind"] == "deform"
    assert list(np.flatnonzero(ts.deform)) == [2, 3, 4] and list(np.flatnonzero(ts.loading)) == [2, 3, 4]
    assert list(np.flatnonzero(ts.unloading)) == [4] and ts.row_for_step(30) == 3 and ts.particles == 6
    assert [g.tau for g in ts.polar] == [0.0, 0.5] and ts.polar_at(0.49).step == 40
    assert ts.polar_for_step(20).count.dtype == np.int64


def test_frame_without_pandas(run, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)  # import pandas fails
    ts = TimeSeries(str(run))
    for method in (ts.frame, ts.polar_frame):
        with pytest.raises(ImportError, match="needs pandas"):
            method()


def test_frame_with_pandas(run):
    pytest.importorskip("pandas")
    ts = TimeSeries(str(run))
    df = ts.frame()
    assert len(df) == 5 and list(df["step"]) == [0, 10, 20, 30, 40]
    assert list(df["box_y"]) == list(ts["box"][:, 1]) and list(df["stress_zx"]) == list(ts["stress"][:, 2, 0])
    assert {"stress_xx", "stress_yz", "box_z", "tau"} <= set(df.columns) and "stress" not in df.columns
    pf = ts.polar_frame()
    assert len(pf) == 36 and list(pf.columns[:6]) == ["group", "tau", "step", "t", "phase", "bin"]
    assert list(pf[pf["tau"] == 0.5]["count"]) == [2] * 18


def test_no_other_reader(src, sources):
    """h5py opens only snapshots, checkpoints and (compare-outputs) any output file, outside
    timeseries.py: the files that call h5py.File are these, each for that."""
    allowed = {"tools/pardem_tools/timeseries.py": "the reader (and a snapshot's mu)",
               "tools/pardem_tools/snapshot.py": "snapshots", "tools/pardem_tools/runs.py": "checkpoints",
               "tools/pardem_tools/jamming.py": "checkpoints", "tools/compare-outputs": "any output, bitwise",
               "tools/bench/minimize_table.py": "a checkpoint", "tools/bench/halo_scaling.py": "a checkpoint's box",
               "tools/bench/gas_check.py": "checkpoints' positions",
               "tools/bench/ten_million.py": "a checkpoint's particles, for LAMMPS"}
    found = {os.path.relpath(p, src) for p, text in sources("tools") if re.search(r"h5py\.File\(", text)}
    assert found == set(allowed), found ^ set(allowed)


SERVO_JOB = ('job = {name = "s"}\n[[phase]]\nname = "compress"\nkind = "isotropic"\n'
             '[[phase]]\nname = "shear"\nkind = "triaxial"\n')


@pytest.fixture(scope="module")
def servo_run(tmp_path_factory):
    """An isotropic compression to a pressure (all three axes stress-controlled) and a triaxial
    phase (x, y stress-controlled, z prescribed), with the stress-control columns."""
    d = tmp_path_factory.mktemp("servo")
    n = 5
    sigma = np.array([[1.0, 1.0, 1.0], [2.0, 2.0, 2.0], [2.0, 2.0, 2.0], [2.0, 2.0, 3.5], [2.0, 2.0, 5.0]])
    strain = np.array([[0, 0, 0], [0.1, 0.1, 0.1], [0, 0, 0], [-0.01, -0.01, 0.05], [-0.03, -0.03, 0.1]])
    with h5py.File(d / "timeseries.h5", "w") as f:
        f["step"] = np.arange(n) * 10
        f["phase"] = np.array([0, 0, 1, 1, 1])
        f["tau"] = np.full(n, np.nan)
        f["stress"] = np.stack([np.diag(s) for s in sigma])
        f["pressure"] = sigma.mean(axis=1)
        f["strain"] = strain
        f["control"] = np.array([[0, 0, 0], [1, 1, 1], [1, 1, 0], [1, 1, 0], [1, 1, 0]], dtype=np.int64)
        q = sigma[:, 2] - 0.5 * (sigma[:, 0] + sigma[:, 1])
        f["q"] = q
        f["q_over_p"] = q / sigma.mean(axis=1)
        f["strain_vol"] = 1.0 - np.prod(1.0 - strain, axis=1)
        f.attrs["job_text"] = SERVO_JOB
    return d


def test_stress_control_columns(servo_run, run):
    ts = TimeSeries(str(servo_run))
    assert list(np.flatnonzero(ts.stress_controlled)) == [1, 2, 3, 4]
    assert ts.servo_phases() == [0, 1] and ts.servo_phases(deviatoric=True) == [1]
    assert list(ts.q_over_p()) == list(ts["q_over_p"]) and ts.q_over_p()[4] == pytest.approx(3.0 / 3.0)
    # another axis, from the stress tensor: q = sigma_xx - (sigma_yy + sigma_zz) / 2 at row 4
    assert ts.q_over_p(axis=0)[4] == pytest.approx((2.0 - (2.0 + 5.0) / 2) / 3.0)
    assert ts.strain_vol()[4] == pytest.approx(1 - 1.03 * 1.03 * 0.9)  # (the lateral axes widen)
    old = TimeSeries(str(run))  # a file without the columns: no servo rows
    assert not old.stress_controlled.any() and old.servo_phases() == []


def test_strain_vol_without_the_column(tmp_path):
    with h5py.File(tmp_path / "timeseries.h5", "w") as f:
        f["step"] = np.arange(2)
        f["strain"] = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, -0.1]])
    assert list(TimeSeries(str(tmp_path)).strain_vol()) == pytest.approx([0.0, 1 - 0.9 * 1.1])


def test_quicklook_triaxial(servo_run, run, tmp_path):
    pytest.importorskip("matplotlib")
    from pardem_tools import quicklook
    (name, eps, qp, ev), = quicklook.servo_curves(TimeSeries(str(servo_run)))
    assert name == "shear" and list(eps) == [0.0, 0.05, 0.1] and list(qp) == pytest.approx([0.0, 0.6, 1.0])
    path = str(servo_run / "timeseries.h5")
    assert quicklook.wants_triaxial([path]) and not quicklook.wants_triaxial([str(run / "timeseries.h5")])
    out = tmp_path / "tri.png"
    quicklook.main([path, "-o", str(out)])  # chosen without --triaxial: no deform rows
    assert out.stat().st_size > 1000
