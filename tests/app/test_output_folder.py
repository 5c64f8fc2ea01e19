#!/usr/bin/python3
"""Output folders are never mixed or lost (issue 12), through real processes (mpirun):
- a second run into the folder of a running one refuses at once, naming the holder's host, pid
  and Slurm job (lock file); a lock left by a dead process on this host is taken over;
- a fresh run into a folder with another run's outputs refuses (exit 5, nothing changed) unless
  --overwrite, which removes them first;
- --restart latest (after a cut at a stop step, checkpoint.stop_at_steps): the newest complete checkpoint (a .tmp is never a candidate; a newest one
  that fails its checks is reported and the previous one used), continued on another rank count,
  ends bitwise identical to the uninterrupted run (tools/compare-outputs); no checkpoint: a clear
  error; a checkpoint of another run into the folder: refused;
- a full disk (a tmpfs of a size computed from the run's own checkpoint sizes: as root, mount -t
  tmpfs): the free-space check refuses the checkpoint, and a real write that runs out of space
  (PARDEM_TEST_NO_SPACE_CHECK=1) says ENOSPC or 'full'; both exit 6, keep the previous checkpoint,
  leave no .tmp and print no HDF5 error stack.
usage: test_output_folder.py BINARY SOURCE_DIR SCRATCH_DIR"""
import os
import shutil
import socket
import subprocess
import sys
import time

import h5py
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import check, finish  # noqa: E402

binary, source, work = sys.argv[1:4]
compare = os.path.join(source, "tools", "compare-outputs")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)


JOB = open(os.path.join(source, "tests", "jobs", "short-cycle.toml")).read()
job = os.path.join(work, "folder.toml")
open(job, "w").write(JOB)


def cmd(np, *args):
    return ["mpirun", "-np", str(np), "--oversubscribe", binary, job] + list(args)


def pardem(*args, np=2, env=None):
    r = subprocess.run(cmd(np, *args), capture_output=True, text=True, env=env)
    r.text = r.stdout + r.stderr
    return r


def listing(d):
    return sorted(os.listdir(d)) if os.path.isdir(d) else []


def text_attr(obj, name):
    v = obj.attrs[name]
    return v.decode() if isinstance(v, bytes) else str(v)


def run_id(d):
    return open(os.path.join(d, "run-id")).read().strip()


def contents(d):
    return {n: open(os.path.join(d, n), "rb").read() for n in listing(d) if os.path.isfile(os.path.join(d, n))}


def same_datasets(a, b):
    """Every dataset of checkpoint a equals b's, bitwise (attributes such as the overrides may differ)."""
    with h5py.File(a) as fa, h5py.File(b) as fb:
        names = []
        fa.visit(lambda n: names.append(n) if isinstance(fa[n], h5py.Dataset) else None)
        return len(names) > 0 and all(n in fb and fa[n][()].tobytes() == fb[n][()].tobytes() for n in names)


# The uninterrupted reference.
ref = os.path.join(work, "ref")
t0 = time.time()
r = pardem("--output", ref)
check(r.returncode == 0, "reference run (%.1f s)" % (time.time() - t0))
check(not os.path.exists(os.path.join(ref, "pardem.lock")), "the lock is released at the end of a run")
ref_id = run_id(ref)
check(len(ref_id) == 16, "a run id is recorded in the folder (%s)" % ref_id)
with h5py.File(os.path.join(ref, "timeseries.h5")) as f:
    check(text_attr(f, "run_id") == ref_id, "the time series carries the run id")
with h5py.File(os.path.join(ref, "checkpoint-load.h5")) as f:
    check(text_attr(f, "run_id") == ref_id, "checkpoints carry the run id")

# A fresh run into a finished run's folder: refused, nothing changed.
before = contents(ref)
r = pardem("--output", ref)
print(r.stderr.splitlines()[0] if r.stderr else "")
check(r.returncode == 5, "fresh run into another run's outputs: exit status 5 (got %s)" % r.returncode)
check("holds the outputs of another run" in r.text and "--overwrite" in r.text and "--restart latest" in r.text,
      "the refusal says why and how to continue or replace")
check(contents(ref) == before, "the refused run changed no file")

# --overwrite removes the other run's outputs first.
ow = os.path.join(work, "overwrite")
shutil.copytree(ref, ow)
shutil.copy(os.path.join(ref, "checkpoint-load.h5"), os.path.join(ow, "checkpoint-step000099999999.h5"))
r = pardem("--output", ow, "--overwrite")
check(r.returncode == 0 and "--overwrite: removed" in r.text, "--overwrite: the run replaces the old outputs")
check("checkpoint-step000099999999.h5" not in listing(ow), "--overwrite: the old run's checkpoints are gone")
check(run_id(ow) != ref_id, "--overwrite: a new run id")
check(subprocess.run([compare, ref, ow, "--quiet"]).returncode == 0, "--overwrite: the new outputs are the reference's")

# Two runs at once: the second refuses at once, naming the holder. The first is held after step
# 1500 (PARDEM_TEST_HOLD) until the test releases it, whatever the machine's speed.
busy = os.path.join(work, "busy")
release = os.path.join(work, "release-busy")
env = dict(os.environ, PARDEM_TEST_HOLD="1500:" + release)
first = subprocess.Popen(cmd(2, "--output", busy), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
held = False
for line in first.stdout:  # (the run's output up to the hold; it then waits, printing nothing)
    if "test hold: holding after step 1500" in line:
        held = True
        break
lock = os.path.join(busy, "pardem.lock")
check(held and os.path.exists(lock), "the first run is held after step 1500, its lock in place")
holder = dict(line.split("=", 1) for line in open(lock).read().split())
t0 = time.time()
r = pardem("--output", busy, "--overwrite")
waited = time.time() - t0
msg = r.stderr.splitlines()[0] if r.stderr else ""
print(msg)
check(r.returncode == 5, "second run into a running one's folder: exit status 5 (got %s)" % r.returncode)
check("is in use by another run (host %s, pid %s, Slurm job none" % (socket.gethostname(), holder["pid"]) in msg,
      "the refusal names host, pid and Slurm job of the holder")
check(first.poll() is None, "the refusal came while the first run was running (%.1f s)" % waited)
check("HDF5-DIAG" not in r.text, "no HDF5 error stack")
open(release, "w").close()
first.communicate()
check(first.returncode == 0, "the first run finishes undisturbed")
check(subprocess.run([compare, ref, busy, "--quiet"]).returncode == 0, "and its outputs are the reference's")

# A stale lock (a dead process on this host) is taken over.
stale = os.path.join(work, "stale")
os.makedirs(stale)
dead = subprocess.Popen(["true"])
dead.wait()
open(os.path.join(stale, "pardem.lock"), "w").write("host=%s\npid=%d\nslurm_job_id=\n" % (socket.gethostname(), dead.pid))
r = pardem("--output", stale, np=1)
check(r.returncode == 0 and "taking over the lock of a run that no longer runs (host %s, pid %d" %
      (socket.gethostname(), dead.pid) in r.text, "a stale lock of a dead pid is taken over with a message")

# --restart latest: cut on 2 ranks at step 4000 (checkpoint.stop_at_steps, exit 75 as on a
# signal), continued on 3.
cut = os.path.join(work, "cut")
r = pardem("--output", cut, "--set", "checkpoint.stop_at_steps=[4000]")
check(r.returncode == 75 and "stopped at step 4000 (checkpoint.stop_at_steps)" in r.text,
      "stop step 4000: exit 75 (got %s)" % r.returncode)
steps = sorted(n for n in listing(cut) if n.startswith("checkpoint-step") and n.endswith(".h5"))
check(steps == ["checkpoint-step000000003000.h5", "checkpoint-step000000004000.h5"],
      "the newest periodic checkpoint and the stop step's (%s)" % steps)
newest = os.path.join(cut, steps[-1])
# Decoys: a .tmp with a later step (never a candidate) and a newer file that fails its checks.
shutil.copy(newest, os.path.join(cut, "checkpoint-step999999999999.h5.tmp"))
bad = os.path.join(cut, "checkpoint-step999999999998.h5")
shutil.copy(newest, bad)
with h5py.File(bad, "r+") as f:
    v = f["particles/velocity"]
    v[0, 0] = v[0, 0] + 1.0
r = pardem("--output", cut, "--restart", "latest", np=3)
print("\n".join(l for l in r.text.splitlines() if "--restart latest" in l))
check(r.returncode == 0, "--restart latest on 3 ranks (got %s)" % r.returncode)
check("checkpoint-step999999999998.h5: dataset 'velocity' does not match its checksum" in r.text and
      "trying the previous checkpoint" in r.text, "the damaged newest checkpoint is reported, the previous one tried")
check("--restart latest: %s (step" % newest in r.text, "the newest complete checkpoint is used (%s)" % steps[-1])
check(".h5.tmp" not in r.text, "a .tmp is never a candidate")
os.remove(bad)
d = subprocess.run([compare, ref, cut, "--ignore", "checkpoint-step*", "--skip-attribute", "job_overrides"],
                   capture_output=True, text=True)
print(d.stdout.strip().splitlines()[-1])
check(d.returncode == 0, "restart latest (2 -> 3 ranks) is bitwise the uninterrupted run")

# No checkpoint: a clear error. Another run's checkpoint into this folder: refused.
r = pardem("--output", os.path.join(work, "empty"), "--restart", "latest")
check(r.returncode == 2 and "--restart latest: no complete checkpoint in" in r.text, "--restart latest without a checkpoint: exit 2, clear message")
r = pardem("--output", cut, "--restart", os.path.join(ref, "checkpoint-relax.h5"))
check(r.returncode == 5 and "belongs to run %s" % ref_id in r.text, "a checkpoint of another run is not continued into this folder")

# Full disk: a tmpfs that holds the gas and compress checkpoints but not the relax one.
sizes = {n: os.path.getsize(os.path.join(ref, "checkpoint-%s.h5" % n)) for n in ("gas", "compress", "relax")}
size = (sizes["gas"] + sizes["compress"] + sizes["relax"] // 2) // 4096 * 4096 + 4096
for label, env in (("free-space check", None), ("real write", dict(os.environ, PARDEM_TEST_NO_SPACE_CHECK="1"))):
    mnt = os.path.join(work, "full-" + label.split()[0])
    os.makedirs(mnt)
    m = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=%d" % size, "tmpfs", mnt], capture_output=True, text=True)
    check(m.returncode == 0, "%s: a %d kB tmpfs (%s)" % (label, size // 1024, m.stderr.strip()))
    if m.returncode != 0:
        continue
    try:
        out = os.path.join(mnt, "run")
        r = subprocess.run(cmd(2, "--output", out, "--set", "output.timeseries=false", "--set", "checkpoint.every_steps=0"),
                           capture_output=True, text=True, env=env, timeout=300)
        text = r.stdout + r.stderr
        print("\n".join(l for l in text.splitlines() if "error" in l))
        check(r.returncode == 6, "%s: exit status 6 (got %s)" % (label, r.returncode))
        want = "not enough space (ENOSPC)" if env is None else "cannot write dataset"
        check(want in text and "error: checkpoint %s/checkpoint-" % out in text and "the previous checkpoint is kept" in text,
              "%s: the message names the file and the reason" % label)
        if env is not None:
            check("ENOSPC" in text or "file system is full" in text, "real write: ENOSPC or a full file system named")
        check("HDF5-DIAG" not in text, "%s: no HDF5 error stack" % label)
        check(not any(n.endswith(".tmp") for n in listing(out)), "%s: no .tmp left (%s)" % (label, listing(out)))
        kept = [n for n in listing(out) if n.startswith("checkpoint-")]
        check(kept and all(same_datasets(os.path.join(ref, n), os.path.join(out, n)) for n in kept),
              "%s: the checkpoints written before are intact (%s)" % (label, ", ".join(kept)))
    except subprocess.TimeoutExpired:
        check(False, "%s: the run hung on the full disk" % label)
    finally:
        subprocess.run(["umount", mnt])

# The time series on a nearly full disk: a tmpfs 400 kB above the 4 MB the time series needs
# free. The run stops cleanly (exit 6, no HDF5 stack, no crash) with the rows and checkpoints so
# far intact; copied to a roomier disk, --restart latest ends exactly as the uninterrupted run.
mnt = os.path.join(work, "full-series")
os.makedirs(mnt)
m = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=%d" % (4000000 + 400 * 1024), "tmpfs", mnt], capture_output=True, text=True)
check(m.returncode == 0, "time series: a 4.4 MB tmpfs (%s)" % m.stderr.strip())
if m.returncode == 0:
    try:
        out = os.path.join(mnt, "run")
        r = subprocess.run(cmd(2, "--output", out), capture_output=True, text=True, timeout=300)
        text = r.stdout + r.stderr
        print("\n".join(l for l in text.splitlines() if "error" in l))
        check(r.returncode == 6 and "time series %s/timeseries.h5: the file system has" % out in text and "ENOSPC ahead" in text,
              "time series: exit 6 before a write fails, with the reason (got %s)" % r.returncode)
        check("HDF5-DIAG" not in text and "Segmentation" not in text, "time series: no HDF5 error stack, no crash")
        moved = os.path.join(work, "full-series-moved")
        shutil.copytree(out, moved)
    finally:
        subprocess.run(["umount", mnt])
    with h5py.File(os.path.join(moved, "timeseries.h5")) as f, h5py.File(os.path.join(ref, "timeseries.h5")) as g:
        n = len(f["step"])
        check(n > 1 and f["s_dev"][()].tobytes() == g["s_dev"][:n].tobytes(), "time series: its %d rows are the reference's" % n)
    r = pardem("--output", moved, "--restart", "latest")
    check(r.returncode == 0, "time series: --restart latest on a roomier disk")
    check(subprocess.run([compare, ref, moved, "--quiet", "--ignore", "checkpoint-step*"]).returncode == 0,
          "time series: the continued run is bitwise the uninterrupted one (nothing lost)")

finish()
