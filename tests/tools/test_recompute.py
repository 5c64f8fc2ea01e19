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
(ctest tools_recompute: --scratch is the fixture's directory)"""
import json
import os
import shutil
import subprocess

import h5py
import numpy as np
import pytest

from pardem_tools.recompute import recompute as recompute_values
from pardem_tools.snapshot import read_snapshot


@pytest.fixture(scope="module")
def recompute(scratch, src):
    """recompute(run, ranks, *extra, tag=""): tools/pardem-recompute under mpirun; (result, its JSON)."""
    out = os.path.join(scratch, "recompute")
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)

    def run(run_dir, ranks, *extra, tag=""):
        js = os.path.join(out, "%s-np%d%s.json" % (os.path.basename(run_dir), ranks, tag))
        cmd = ["mpirun", "-np", str(ranks), "--oversubscribe", "/usr/bin/python3",
               os.path.join(src, "tools", "pardem-recompute"), run_dir, "--json", js] + list(extra)
        r = subprocess.run(cmd, capture_output=True, text=True)
        print(" ".join(cmd), "->", r.returncode)
        print(r.stdout[-1500:])
        with open(js) as f:
            return r, json.load(f)
    run.out = out
    return run


@pytest.fixture(scope="module")
def results(scratch, recompute):
    """The 2-rank recomputation of both uniaxial fixture runs, checked against the engine's rows."""
    results = {}
    # polar groups on snapshot steps: tau 0, 0.25, ..., 1 in the full run; the branch starts at step 0
    # (its tau = 0 group is the initial state, and snapshots come after steps)
    for name, polar_groups in (("uniaxial-mu0.1", 5), ("uniaxial-mu0", 4)):
        r, data = recompute(os.path.join(scratch, name), 2)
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
    return results


@pytest.fixture(scope="module")
def dense_snapshot(results):
    """The first snapshot of the mu = 0.1 run with more than 1000 contacts, and its values."""
    snaps = results["uniaxial-mu0.1"]["snapshots"]
    snap = sorted(s["file"] for s in snaps if s["contacts"] > 1000)[0]
    return snap, [s for s in snaps if s["file"] == snap][0]["values"]


def test_recomputed_equals_the_engine(results):
    mu0 = [s for s in results["uniaxial-mu0"]["snapshots"] if s["contacts"] > 0]
    assert all(s["values"]["phi_wst"] == 0 and s["values"]["phi_sst"] == 0 for s in mu0)
    assert all(max(s["values"]["polar"]["mean_mobilization"]) == 0 for s in mu0)


def test_rank_count_independence(results, recompute, scratch):
    # 1, 2 and 3 ranks, identical values
    run = os.path.join(scratch, "uniaxial-mu0.1")
    for ranks in (1, 3):
        r, data = recompute(run, ranks)
        assert r.returncode == 0, r.stdout + r.stderr
        assert data["ranks"] == ranks
        for a, b in zip(data["snapshots"], results["uniaxial-mu0.1"]["snapshots"]):
            assert a["values"] == b["values"], (ranks, a["step"])


def altered(snap, path, change):
    """A copy of the snapshot at path, change(file) applied to it (h5py, r+)."""
    shutil.copy(snap, path)
    with h5py.File(path, "r+") as f:
        change(f)
    return path


def test_perturbed_snapshot_is_caught(dense_snapshot, recompute, scratch):
    # one normal force changed by 1e-6 relative (a contact far from the Coulomb limit, so that its
    # class stays the same and only the sums move)
    def perturb(f):
        fn = f["contacts/force_normal"]
        ft = f["contacts/force_tangential"][()]
        mob = (ft ** 2).sum(axis=1) ** 0.5 / (f.attrs["mu"] * fn[()])
        k = int(((mob < 0.5) & (fn[()] > 0)).argmax())
        fn[k] = fn[k] * (1 + 1e-6)
    bad = altered(dense_snapshot[0], os.path.join(recompute.out, "perturbed.h5"), perturb)
    r, data = recompute(os.path.join(scratch, "uniaxial-mu0.1"), 2, "--snapshot", bad, tag="-perturbed")
    assert r.returncode == 1, r.returncode
    assert 0 < data["max_rel_diff"] < 1e-5, data["max_rel_diff"]
    print("perturbed snapshot: detected (max relative difference %.2e)" % data["max_rel_diff"])


def test_inverted_flags_change_nothing(dense_snapshot, recompute, scratch):
    def invert(f):
        flags = f["contacts/sliding"]
        flags[...] = 1 - flags[()]
    flipped = altered(dense_snapshot[0], os.path.join(recompute.out, "flags-inverted.h5"), invert)
    r, data = recompute(os.path.join(scratch, "uniaxial-mu0.1"), 2, "--snapshot", flipped, tag="-flipped")
    assert r.returncode == 0 and data["max_rel_diff"] == 0.0, (r.returncode, data["max_rel_diff"])
    assert data["snapshots"][0]["values"] == dense_snapshot[1], "inverted flags changed the recomputed values"


def test_contact_on_the_coulomb_limit_slides(dense_snapshot, recompute):
    snap, base = dense_snapshot
    s0 = read_snapshot(snap)
    ratio = np.sqrt((s0.force_tangential ** 2).sum(1)) / (s0.mu * s0.force_normal)
    k = int(np.flatnonzero((~s0.sliding) & (s0.force_normal > 0) & (ratio > 0.1) & (ratio < 0.5))[0])

    def to_limit(f):
        ft = f["contacts/force_tangential"]
        row = ft[k]
        ft[k] = row * (s0.mu * s0.force_normal[k] / np.sqrt(np.sum(row * row))) * (1 + 1e-12)
    at_limit = altered(snap, os.path.join(recompute.out, "at-limit.h5"), to_limit)
    moved = recompute_values(read_snapshot(at_limit))
    M = s0.contacts
    slid = [round(v[c] * M) for v in (base, moved) for c in ("phi_wsl", "phi_ssl")]
    assert slid[2] + slid[3] == slid[0] + slid[1] + 1, slid
    assert read_snapshot(at_limit).sliding[k] == 0
    print("contact %d put on the Coulomb limit with its flag false: sliding %d -> %d of %d"
          % (k, slid[0] + slid[1], slid[2] + slid[3], M))


def test_flag_against_force_criterion(results):
    # over every fixture snapshot (mu = 0.1)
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
