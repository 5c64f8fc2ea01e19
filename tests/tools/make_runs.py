#!/usr/bin/python3
"""Fixture of the tools' tests: small real runs on 2 MPI ranks (about 30 s together).

  uniaxial-mu0.1   tests/tools/small.toml: N = 600, preparation + uniaxial cycle, mu = 0.1,
                   snapshots every 1000 steps (all of them time-series rows), polar at tau 0 ... 1
  uniaxial-mu0     the cycle again from uniaxial-mu0.1's relaxed packing with mu = 0
  isotropic-mu0    isotropic loading of that packing to v = 0.82, mu = 0
  isotropic-mu0.1  the same with mu = 0.1
usage: make_runs.py BINARY SOURCE_DIR SCRATCH_DIR"""
import os
import shutil
import subprocess
import sys

binary, src, work = sys.argv[1:4]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
jobs = os.path.join(src, "tests", "tools")


def run(job, out, *sets):
    cmd = ["mpirun", "-np", "2", "--oversubscribe", binary, os.path.join(jobs, job), "--output", os.path.join(work, out)]
    for s in sets:
        cmd += ["--set", s]
    r = subprocess.run(cmd, capture_output=True, text=True)
    print(" ".join(cmd))
    print(r.stdout[-600:])
    assert r.returncode == 0, r.stderr
    assert os.path.exists(os.path.join(work, out, "timeseries.h5")), out


run("small.toml", "uniaxial-mu0.1")
relaxed = "particles.start_from=" + os.path.join(work, "uniaxial-mu0.1", "checkpoint-relax.h5")
run("branch-uniaxial.toml", "uniaxial-mu0", relaxed, "contact.mu=0")
run("branch-isotropic.toml", "isotropic-mu0", relaxed, "contact.mu=0")
run("branch-isotropic.toml", "isotropic-mu0.1", relaxed)
print("tools fixture runs: ok")
