#!/usr/bin/python3
"""tools/pardem-recompute on the fixture runs (make_runs.py):
- the stress, fabric, S_dev, F_dev, coordination, contact fractions and polar distributions
  recomputed from every snapshot equal the engine's time-series values to round-off (tolerance
  1e-10; the largest relative difference is printed), for mu = 0.1 and mu = 0;
- the mpi4py path gives identical results (every value, bit for bit) on 1, 2 and 3 ranks;
- a snapshot with one perturbed contact force is caught (exit status 1);
- the contact classes come from the forces, not from the stored sliding flag: inverting every
  flag changes no recomputed value, and a sticking contact whose tangential force is put on the
  Coulomb limit (flag left false) moves one contact into sliding; the flag-versus-force table
  has no flagged contact off the limit, and on the fixture none at the limit unflagged for
  eps <= 1e-6 (so the engine's flag classes and the force classes agree there).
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

# A corrupted snapshot is caught: one normal force changed by 1e-6 relative (a contact far from
# the Coulomb limit, so that its class stays the same and only the sums move).
snap = sorted(s["file"] for s in results["uniaxial-mu0.1"]["snapshots"] if s["contacts"] > 1000)[0]
bad = os.path.join(out, "perturbed.h5")
shutil.copy(snap, bad)
with h5py.File(bad, "r+") as f:
    fn = f["contacts/force_normal"]
    ft = f["contacts/force_tangential"][()]
    mob = (ft ** 2).sum(axis=1) ** 0.5 / (f.attrs["mu"] * fn[()])
    k = int(((mob < 0.5) & (fn[()] > 0)).argmax())
    fn[k] = fn[k] * (1 + 1e-6)
r, data = recompute(run, 2, "--snapshot", bad, tag="-perturbed")
assert r.returncode == 1, r.returncode
assert 0 < data["max_rel_diff"] < 1e-5, data["max_rel_diff"]
print("perturbed snapshot: detected (max relative difference %.2e)" % data["max_rel_diff"])

# The classes come from the forces, not from the stored flag.
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.join(src, "tools"))
from pardem_tools.snapshot import read_snapshot  # noqa: E402
from pardem_tools.recompute import recompute as recompute_values  # noqa: E402

base = [s for s in results["uniaxial-mu0.1"]["snapshots"] if s["file"] == snap][0]["values"]
flipped = os.path.join(out, "flags-inverted.h5")
shutil.copy(snap, flipped)
with h5py.File(flipped, "r+") as f:
    flags = f["contacts/sliding"]
    flags[...] = 1 - flags[()]
r, data = recompute(run, 2, "--snapshot", flipped, tag="-flipped")
assert r.returncode == 0 and data["max_rel_diff"] == 0.0, (r.returncode, data["max_rel_diff"])
assert data["snapshots"][0]["values"] == base, "inverted flags changed the recomputed values"
print("inverted sliding flags: recomputed values unchanged, still equal to the engine's rows")

at_limit = os.path.join(out, "at-limit.h5")
shutil.copy(snap, at_limit)
s0 = read_snapshot(snap)
ratio = np.sqrt((s0.force_tangential ** 2).sum(1)) / (s0.mu * s0.force_normal)
k = int(np.flatnonzero((~s0.sliding) & (s0.force_normal > 0) & (ratio > 0.1) & (ratio < 0.5))[0])
with h5py.File(at_limit, "r+") as f:
    ft = f["contacts/force_tangential"]
    row = ft[k]
    ft[k] = row * (s0.mu * s0.force_normal[k] / np.sqrt(np.sum(row * row))) * (1 + 1e-12)
moved = recompute_values(read_snapshot(at_limit))
M = s0.contacts
slid = [round(v[c] * M) for v in (base, moved) for c in ("phi_wsl", "phi_ssl")]
assert slid[2] + slid[3] == slid[0] + slid[1] + 1, slid
assert read_snapshot(at_limit).sliding[k] == 0
print("contact %d put on the Coulomb limit with its flag false: sliding %d -> %d of %d"
      % (k, slid[0] + slid[1], slid[2] + slid[3], M))

# Flag against force criterion over every fixture snapshot (mu = 0.1).
for s in results["uniaxial-mu0.1"]["snapshots"]:
    c = s["sliding_check"]
    assert c["contacts"] == s["contacts"]
    for eps, (n, force_only, flag_only) in zip(c["eps"], c["counts"]):
        assert flag_only == 0, (s["step"], eps)               # a flagged contact is on the limit
        assert n == c["flagged"] + force_only
        if eps <= 1e-6:
            assert force_only == 0, (s["step"], eps, force_only)
last = results["uniaxial-mu0.1"]["snapshots"][-1]["sliding_check"]
assert last["counts"][-1][1] > 0, last   # eps = 1e-2 counts contacts the flag misses
print("flag vs |f_t| >= (1 - eps) mu f_n: identical for eps <= 1e-6, eps = 1e-2 adds %d of %d at the last snapshot"
      % (last["counts"][-1][1], last["contacts"]))
