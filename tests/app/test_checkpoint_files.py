#!/usr/bin/python3
"""Checkpoints through real processes (mpirun, 2 ranks):
- SIGTERM to the ranks and SIGUSR1 to mpirun (each sent while the run is held at a known step,
  PARDEM_TEST_HOLD): the step finishes, a checkpoint is written, exit 75, and --restart from it
  ends in the state of the uninterrupted run; checkpoint.stop_at_steps cuts a run the same way at
  given steps (continued on 3, then 1 ranks);
- SIGKILL while a checkpoint is being written: the previous checkpoint stays intact and restarts;
- corrupt inputs (truncated, foreign HDF5, wrong version, missing dataset, altered data, not HDF5,
  missing file): each its message, exit status 4, nothing written;
- branching: a job that starts from the loaded checkpoint (start_from) and only unloads ends
  exactly where the full run's unloading ended; a LAMMPS data file and the equivalent CSV start
  identical runs;
- snapshots: HDF5 files and an XDMF sidecar that describes them.
usage: test_checkpoint_files.py BINARY SCRATCH_DIR"""
import os
import shutil
import signal
import subprocess
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import check, finish  # noqa: E402

binary, work = sys.argv[1:3]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)


# The short cycle of the folder tests (N = 300, tests/jobs/short-cycle.toml) with its own seed,
# particle files, and checkpoints at phase ends only (so that a signal's is the only step one).
JOB = open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "jobs", "short-cycle.toml")).read()
for old, new in (("seed = 5", "seed = 3"), ("every_steps = 1500", "every_steps = 0"),
                 ("progress_seconds = 0\n", "progress_seconds = 0\nparticle_files = true\n")):
    assert old in JOB, old
    JOB = JOB.replace(old, new)
job = os.path.join(work, "ckpt.toml")
open(job, "w").write(JOB)


def pardem(*args, env=None, np=2):
    return subprocess.run(["mpirun", "-np", str(np), "--oversubscribe", binary] + list(args),
                          capture_output=True, text=True, env=env)


def start(*args, env=None):
    return subprocess.Popen(["mpirun", "-np", "2", "--oversubscribe", binary] + list(args),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)


def wait_for(proc, text, log):
    """Reads the process's output until a line contains text; returns False if it ended first."""
    for line in proc.stdout:
        log.append(line)
        if text in line:
            return True
    return False


def ranks_of(proc):
    return [int(p) for p in subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True,
                                           text=True).stdout.split()]


def same_particles(a, b):
    return open(a).read() == open(b).read()


# The uninterrupted run.
ref = os.path.join(work, "ref")
r = pardem(job, "--output", ref)
check(r.returncode == 0, "reference run")
final = os.path.join(ref, "particles-unload.csv")
for name in ("gas", "compress", "relax", "load", "unload"):
    check(os.path.exists(os.path.join(ref, "checkpoint-%s.h5" % name)), "checkpoint at the end of " + name)

# SIGTERM to the ranks (what a batch system sends to a job's processes), sent while the run is
# held after step 6000 (PARDEM_TEST_HOLD, in the relax phase): it stops after step 6001 whatever
# the machine's speed.
out = os.path.join(work, "term")
p = start(job, "--output", out, env=dict(os.environ, PARDEM_TEST_HOLD="6000"))
log = []
check(wait_for(p, "test hold: holding after step 6000", log), "run is held after step 6000")
for pid in ranks_of(p):
    os.kill(pid, signal.SIGTERM)
rest = p.communicate()[0]
log.append(rest)
text = "".join(log)
check(p.returncode == 75, "SIGTERM: exit status 75 (got %s)" % p.returncode)
check("stopped by signal 15 (SIGTERM) at step 6001" in text and "--restart" in text,
      "SIGTERM: message names the step, the checkpoint and how to continue")
ckpts = sorted(f for f in os.listdir(out) if f.startswith("checkpoint-step"))
check(ckpts == ["checkpoint-step000000006001.h5"], "SIGTERM: one signal checkpoint written, of step 6001 (%s)" % ckpts)
if ckpts:
    r = pardem(job, "--output", out, "--restart", os.path.join(out, ckpts[-1]))
    check(r.returncode == 0, "restart after SIGTERM")
    check(same_particles(final, os.path.join(out, "particles-unload.csv")), "restart after SIGTERM ends in the uninterrupted state")
    with h5py.File(os.path.join(ref, "timeseries.h5")) as a, h5py.File(os.path.join(out, "timeseries.h5")) as b:
        check(all(a[k][:].tobytes() == b[k][:].tobytes() for k in a if k != "polar"), "restart after SIGTERM: identical time series (bytes)")

# SIGUSR1 to mpirun (Open MPI forwards it to the ranks), held after step 1000 (compress).
out = os.path.join(work, "usr1")
p = start(job, "--output", out, env=dict(os.environ, PARDEM_TEST_HOLD="1000"))
log = []
check(wait_for(p, "test hold: holding after step 1000", log), "run is held after step 1000")
p.send_signal(signal.SIGUSR1)
log.append(p.communicate()[0])
check(p.returncode == 75, "SIGUSR1 to mpirun: exit status 75 (got %s)" % p.returncode)
check("stopped by signal 10 (SIGUSR1) at step 1001" in "".join(log) and
      os.path.exists(os.path.join(out, "checkpoint-step000000001001.h5")), "SIGUSR1: checkpoint of step 1001")

# A stop step (checkpoint.stop_at_steps) in the relax phase: checkpoint, exit 75, as a signal
# would, at exactly that step; the restart ends in the uninterrupted state.
out = os.path.join(work, "stop")
r = pardem(job, "--output", out, "--set", "checkpoint.stop_at_steps=[7000, 3000]")
check(r.returncode == 75 and "stopped at step 3000 (checkpoint.stop_at_steps)" in r.stderr,
      "stop step 3000: exit status 75 and the step named (got %s)" % r.returncode)
r = pardem(job, "--output", out, "--restart", "latest", "--set", "checkpoint.stop_at_steps=[7000, 3000]", np=3)
check(r.returncode == 75 and "--restart latest: %s/checkpoint-step000000003000.h5 (step 3000)" % out in r.stdout + r.stderr
      and "stopped at step 7000" in r.stderr, "restart on 3 ranks from step 3000, stopped again at step 7000")
r = pardem(job, "--output", out, "--restart", "latest", "--set", "checkpoint.stop_at_steps=[7000, 3000]", np=1)
check(r.returncode == 0 and same_particles(final, os.path.join(out, "particles-unload.csv")),
      "restart on 1 rank from step 7000 runs to the end, in the uninterrupted state")

# SIGKILL while the second checkpoint (end of compress) is being written.
out = os.path.join(work, "kill")
env = dict(os.environ, PARDEM_TEST_CHECKPOINT_PAUSE="120@2")
p = start(job, "--output", out, env=env)
log = []
check(wait_for(p, "pausing", log), "the run pauses inside its second checkpoint")
for pid in ranks_of(p):
    os.kill(pid, signal.SIGKILL)
p.kill()
p.communicate()
check(not os.path.exists(os.path.join(out, "checkpoint-compress.h5")), "SIGKILL: the interrupted checkpoint was never renamed into place")
check(os.path.exists(os.path.join(out, "checkpoint-compress.h5.tmp")), "SIGKILL: only its temporary file is left")
r = pardem(job, "--output", out, "--restart", os.path.join(out, "checkpoint-gas.h5"))
check(r.returncode == 0, "SIGKILL: the previous checkpoint restarts")
check(same_particles(final, os.path.join(out, "particles-unload.csv")), "SIGKILL: ... and ends in the uninterrupted state")

# Corrupt inputs.
good = os.path.join(ref, "checkpoint-load.h5")
bad = os.path.join(work, "bad")
os.makedirs(bad)


def variant(name, edit):
    path = os.path.join(bad, name + ".h5")
    shutil.copy(good, path)
    with h5py.File(path, "r+") as f:
        edit(f)
    return path


cases = []
trunc = os.path.join(bad, "truncated.h5")
data = open(good, "rb").read()
open(trunc, "wb").write(data[: len(data) // 2])
cases.append(("truncated", trunc, "truncated or damaged"))
cases.append(("foreign HDF5", os.path.join(ref, "timeseries.h5"), "not a pardem-mpi checkpoint"))
cases.append(("wrong version", variant("version", lambda f: f.attrs.modify("format_version", 99)), "format version 99, this pardem-mpi reads version 1"))
cases.append(("missing dataset", variant("missing", lambda f: f["particles"].__delitem__("velocity")), "dataset 'velocity' is missing"))


def alter(f):
    v = f["particles/velocity"][:]
    v[7, 1] += 1e-9
    f["particles/velocity"][:] = v


cases.append(("altered data", variant("altered", alter), "'velocity' does not match its checksum"))
text_file = os.path.join(bad, "notes.h5")
open(text_file, "w").write("not a checkpoint\n")
cases.append(("not HDF5", text_file, "not an HDF5 file"))
cases.append(("missing file", os.path.join(bad, "nothing.h5"), "no such file"))
for what, path, message in cases:
    out = os.path.join(bad, "out-" + what.replace(" ", "-"))
    r = pardem(job, "--output", out, "--restart", path)
    want = 2 if what == "missing file" else 4  # a file that is not there is a command-line mistake
    check(r.returncode == want and message in r.stderr and path in r.stderr,
          "%s: exit %d and '%s' (got %d: %s)" % (what, want, message, r.returncode, r.stderr.strip()[:200]))
    check(not os.path.exists(out), "%s: nothing written" % what)

# Branching: unloading only, from the loaded state.
branch = os.path.join(work, "branch.toml")
body = JOB.split("[[phase]]")[0].replace("count = 300\nradius_mean = 1.0\npolydispersity = 1.5\n", "")
body = body.replace("[particles]\n", "[particles]\nstart_from = \"ref/checkpoint-load.h5\"\n")
open(branch, "w").write(body + "[[phase]]" + JOB.split("[[phase]]")[-1])
r = pardem(branch, "--output", os.path.join(work, "branch-out"))
check(r.returncode == 0, "branch job from the loaded checkpoint runs (%s)" % r.stderr.strip()[:200])
check(same_particles(final, os.path.join(work, "branch-out", "particles-unload.csv")),
      "branch (unloading only) ends exactly where the full run's unloading ended")

# The same packing as CSV and as LAMMPS data starts identical runs (ids 1..N map to 0..N-1).
rows = np.loadtxt(os.path.join(ref, "particles-relax.csv"), delimiter=",", skiprows=2)
box = [float(x) for x in open(os.path.join(ref, "particles-relax.csv")).readline().split()[2:5]]
lmp = os.path.join(work, "packing.data")
with open(lmp, "w") as f:
    f.write("LAMMPS data file\n\n%d atoms\n1 atom types\n\n" % len(rows))
    for a, L in zip("xyz", box):
        f.write("0 %.17g %slo %shi\n" % (L, a, a))
    f.write("\nAtoms # sphere\n\n")
    for r_ in rows:
        f.write("%d 1 %.17g 2000 %.17g %.17g %.17g\n" % (int(r_[0]) + 1, 2 * r_[1], r_[2], r_[3], r_[4]))
    f.write("\nVelocities\n\n")
    for r_ in rows:
        f.write("%d %.17g %.17g %.17g %.17g %.17g %.17g\n" % ((int(r_[0]) + 1,) + tuple(r_[5:11])))
load_only = JOB.split("[[phase]]")[0].replace("count = 300\nradius_mean = 1.0\npolydispersity = 1.5\n", "")
load_phase = "[[phase]]" + JOB.split("[[phase]]")[4].replace("tau_end = 0.5", "tau_end = 0.1")
for name, src in (("csv", os.path.join(ref, "particles-relax.csv")), ("lammps", lmp)):
    path = os.path.join(work, "from-%s.toml" % name)
    open(path, "w").write(load_only.replace("[particles]\n", "[particles]\nstart_from = \"%s\"\n" % src) + load_phase)
    r = pardem(path, "--output", os.path.join(work, "from-" + name))
    check(r.returncode == 0, "start from %s (%s)" % (name, r.stderr.strip()[:200]))
check(same_particles(os.path.join(work, "from-csv", "particles-load.csv"), os.path.join(work, "from-lammps", "particles-load.csv")),
      "a LAMMPS data file and the same CSV start identical runs")

# Snapshots with an XDMF sidecar.
snap = os.path.join(work, "snap")
r = pardem(job, "--output", snap, "--set", "output.snapshot_every=1000", "--set", "checkpoint.at_phase_end=false")
check(r.returncode == 0, "run with snapshots")
xdmf = os.path.join(snap, "snapshots.xdmf")
check(os.path.exists(xdmf), "snapshots.xdmf written")
grids = ET.parse(xdmf).getroot().findall(".//Grid[@GridType='Uniform']")
files = sorted(os.listdir(os.path.join(snap, "snapshots")))
check(len(grids) == len(files) > 3, "one XDMF grid per snapshot file (%d, %d)" % (len(grids), len(files)))
ok = True
for g in grids:
    for item in g.iter("DataItem"):
        fname, dset = item.text.split(":/")
        dims = [int(x) for x in item.attrib["Dimensions"].split()]
        with h5py.File(os.path.join(snap, fname)) as f:
            ok = ok and list(f[dset].shape) == dims and f.attrs["particles"] == 300
check(ok, "every XDMF data item names an existing dataset of the stated shape")
with h5py.File(os.path.join(snap, "snapshots", files[-1])) as f:
    x = f["position"][:]
    check(np.all(x >= 0) and np.all(x < f.attrs["box"]) and np.array_equal(f["id"][:], np.arange(300)),
          "snapshot positions inside the box, rows sorted by id")

finish()
