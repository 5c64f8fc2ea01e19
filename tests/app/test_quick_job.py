#!/usr/bin/python3
"""End-to-end: jobs/quick.toml on 2 real MPI ranks writes the documented time series
(docs/output-files.md), with polar groups at the requested tau and sane values.
usage: test_quick_job.py BINARY SOURCE_DIR SCRATCH_DIR"""
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

binary, src, work = sys.argv[1:4]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
out = os.path.join(work, "quick")
cmd = ["mpirun", "-np", "2", "--oversubscribe", binary, os.path.join(src, "jobs", "quick.toml"),
       "--output", out, "--set", "output.progress_seconds=0", "--set", "output.particle_files=true"]
run = subprocess.run(cmd, capture_output=True, text=True)
print(run.stdout[-3000:])
assert run.returncode == 0, run.stderr
assert "done:" in run.stdout and "time (s, rank 0 / max over ranks): pair" in run.stdout

expected = ["step", "t", "phase", "tau", "box", "strain", "strain_true", "strain_dev", "strain_dev_true",
            "strain_rate", "volume_fraction", "stress", "stress_kinetic", "pressure", "stress_dev", "s_dev",
            "s_dev_signed", "fabric", "f_dev", "f_dev_signed", "contacts", "rattlers", "coordination",
            "coordination_nonrattler", "e_kin", "e_kin_rot", "e_elastic", "e_elastic_t", "mean_fn",
            "unbalanced_force", "inertial_number", "phi_wsl", "phi_ssl", "phi_wst", "phi_sst", "max_overlap"]
with h5py.File(os.path.join(out, "timeseries.h5"), "r") as f:
    missing = [k for k in expected if k not in f]
    assert not missing, missing
    n = len(f["t"])
    assert n > 100, n
    assert f["stress"].shape == (n, 3, 3) and f["box"].shape == (n, 3)
    for k in expected:
        assert "description" in f[k].attrs, k
    phase, tau = f["phase"][:], f["tau"][:]
    assert set(np.unique(phase)) == {0, 1, 2, 3, 4}
    deform = phase >= 3
    assert np.all(np.isnan(tau[~deform])) and np.all(np.isfinite(tau[deform]))
    v = f["volume_fraction"][:]
    assert abs(v[0] - 0.3) < 1e-6 and abs(v[deform].max() - 0.82) < 1e-3, (v[0], v[deform].max())
    fr = f["phi_wsl"][:] + f["phi_ssl"][:] + f["phi_wst"][:] + f["phi_sst"][:]
    dense = f["contacts"][:] > 0
    assert np.allclose(fr[dense], 1.0, atol=1e-12)
    # Quasi-static enough and the prepared state relaxed: the relax phase ended on its criteria.
    assert "relaxed at" in run.stdout
    # Strains are measured from the box at tau = 0 and follow the cosine path exactly:
    # e_zz = e (1 - cos 2 pi tau) / 2 with e = 1 - v0/v_max.
    e = 1 - 0.66 / 0.82
    ezz = f["strain"][:][deform, 2]
    assert np.allclose(ezz, e * (1 - np.cos(2 * np.pi * tau[deform])) / 2, rtol=0, atol=1e-12)
    assert np.allclose(f["strain_dev"][:][deform], np.abs(ezz), atol=1e-15)
    assert np.all(f["strain"][:][deform, 0] == 0) and np.all(f["strain"][:][deform, 1] == 0)
    assert f.attrs["job_text"] and float(f.attrs["dt"]) > 0
    pol = f["polar"]
    taus = sorted(float(pol[g].attrs["tau"]) for g in pol)
    assert taus == [0.0, 0.17, 0.35, 0.5, 0.75, 1.0], taus
    for g in pol:
        p = pol[g]
        th, dens = p["theta"][:], p["density"][:]
        assert len(th) == 18
        lo, hi = np.arange(18) * np.pi / 18, np.arange(1, 19) * np.pi / 18
        assert abs(np.sum(dens * (np.cos(lo) - np.cos(hi))) - 1.0) < 1e-12
        assert np.allclose(dens, dens[::-1]) and np.all(p["mean_fn"][:] > 0)
for name in ("gas", "compress", "relax", "load", "unload"):
    assert os.path.exists(os.path.join(out, "particles-%s.csv" % name)), name
print("quick job: %d rows, polar at %s: ok" % (n, taus))
