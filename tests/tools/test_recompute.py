#!/usr/bin/python3
"""tools/pardem-recompute on the fixture runs (make_runs.py):
- the stress, fabric, S_dev, F_dev, coordination, contact fractions and polar distributions
  recomputed from every snapshot equal the engine's time-series values to round-off (tolerance
  1e-10; the largest relative difference is printed), for mu = 0.1 and mu = 0;
- the mpi4py path gives identical results (every value, bit for bit) on 1, 2 and 3 ranks;
- a snapshot with one perturbed contact force is caught (exit status 1).
usage: test_recompute.py SOURCE_DIR SCRATCH_DIR (the fixture's directory)"""
import json
import os
import shutil
import subprocess
import sys

import h5py

src, work = sys.argv[1:3]
tool = os.path.join(src, "tools", "pardem-recompute")
out = os.path.join(work, "recompute")
shutil.rmtree(out, ignore_errors=True)
os.makedirs(out)


def recompute(run, ranks, *extra, tag=""):
    js = os.path.join(out, "%s-np%d%s.json" % (os.path.basename(run), ranks, tag))
    cmd = ["mpirun", "-np", str(ranks), "--oversubscribe", "/usr/bin/python3", tool, run, "--json", js] + list(extra)
    r = subprocess.run(cmd, capture_output=True, text=True)
    print(" ".join(cmd), "->", r.returncode)
    print(r.stdout[-1500:])
    with open(js) as f:
        return r, json.load(f)


results = {}
# polar groups on snapshot steps: tau 0, 0.25, ..., 1 in the full run; the branch starts at step 0
# (its tau = 0 group is the initial state, and snapshots come after steps)
for name, polar_groups in (("uniaxial-mu0.1", 5), ("uniaxial-mu0", 4)):
    run = os.path.join(work, name)
    r, data = recompute(run, 2)
    assert r.returncode == 0, r.stdout + r.stderr
    snaps = data["snapshots"]
    compared = [s for s in snaps if s["compared"]]
    assert len(compared) == len(snaps), "every snapshot step must be a row with small.toml"
    with_polar = [s for s in compared if "polar.count" in s["diffs"]]
    assert len(with_polar) == polar_groups, len(with_polar)
    assert any(s["contacts"] > 1000 for s in compared)          # dense states were compared
    keys = set(compared[-1]["diffs"])
    for k in ("stress", "fabric", "s_dev", "f_dev", "coordination", "coordination_nonrattler",
              "phi_wsl", "phi_ssl", "phi_wst", "phi_sst", "polar.density", "polar.mean_fn",
              "polar.mean_mobilization"):
        assert k in keys, k
    worst = max(max(s["diffs"].values()) for s in compared)
    assert worst <= 1e-10 and worst == data["max_rel_diff"], worst
    print("%s: %d snapshots, largest relative difference %.3e" % (name, len(compared), worst))
    results[name] = data
mu0 = [s for s in results["uniaxial-mu0"]["snapshots"] if s["contacts"] > 0]
assert all(s["values"]["phi_wst"] == 0 and s["values"]["phi_sst"] == 0 for s in mu0)
assert all(max(s["values"]["polar"]["mean_mobilization"]) == 0 for s in mu0)

# Rank-count independence of the Python recomputation: 1, 2 and 3 ranks, identical values.
run = os.path.join(work, "uniaxial-mu0.1")
for ranks in (1, 3):
    r, data = recompute(run, ranks)
    assert r.returncode == 0, r.stdout + r.stderr
    assert data["ranks"] == ranks
    for a, b in zip(data["snapshots"], results["uniaxial-mu0.1"]["snapshots"]):
        assert a["values"] == b["values"], (ranks, a["step"])
print("1, 2 and 3 ranks: identical recomputed values")

# A corrupted snapshot is caught: one normal force changed by 1e-6 relative.
snap = sorted(s["file"] for s in results["uniaxial-mu0.1"]["snapshots"] if s["contacts"] > 1000)[0]
bad = os.path.join(out, "perturbed.h5")
shutil.copy(snap, bad)
with h5py.File(bad, "r+") as f:
    fn = f["contacts/force_normal"]
    fn[0] = fn[0] * (1 + 1e-6)
r, data = recompute(run, 2, "--snapshot", bad, tag="-perturbed")
assert r.returncode == 1, r.returncode
assert 0 < data["max_rel_diff"] < 1e-5, data["max_rel_diff"]
print("perturbed snapshot: detected (max relative difference %.2e)" % data["max_rel_diff"])
