#!/usr/bin/python3
"""Batch submission on a real Slurm (issue 12): tools/slurm-local starts munged, slurmctld and
slurmd on this machine (if Slurm cannot start, this test FAILS with the reason; it never skips),
tools/pardem-submit writes and submits the batch script, and:
1. a chained job cut twice on 2 ranks, each link submitting the next, then resumed on 3 ranks
   until done, ends bitwise identical, dataset by dataset, to the uninterrupted run
   (tools/pardem-submit --local, 2 ranks). Both cuts are at known steps, whatever the machine's
   speed: link 1 at step 3000 by checkpoint.stop_at_steps, link 2 by a real
   `scancel --signal=USR1 -b` (what Slurm does LEAD seconds before the time limit) through the
   batch script's trap, sent while the run is held after step 4500 (PARDEM_TEST_HOLD), so that it
   stops after step 4501;
2. an array over three mu values ends with three complete folders <output>/contact.mu=<value>/;
3. a task whose rank is killed with SIGKILL (held after its checkpoint of step 3000) stops its chain (logs kept), and a resubmission with
   --resume continues from the last checkpoint written before the kill, taking over the dead
   run's lock, and ends identical to the uninterrupted run;
4. two runs into one folder: the second refuses at once, naming the first's host, pid and job
   (the first is held after step 1500 until the test releases it).
No step waits on the machine's speed: the waits below are bounds for a failure only.
usage: test_slurm.py BINARY SOURCE_DIR SCRATCH_DIR"""
import glob
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time

import h5py

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import check, finish  # noqa: E402

binary, source, work = sys.argv[1:4]
tools = os.path.join(source, "tools")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)


# The local Slurm: started here (idempotent), so a clean machine needs nothing else.
st = subprocess.run([os.path.join(tools, "slurm-local"), "start"], capture_output=True, text=True)
print(st.stdout + st.stderr, end="")
check(st.returncode == 0, "tools/slurm-local start: a one-node Slurm runs (%s)" % (st.stdout + st.stderr).strip())
if st.returncode != 0:
    finish()
os.environ["SLURM_CONF"] = re.search(r"SLURM_CONF=(\S+)\)", st.stdout).group(1)
# The local node declares more CPUs than the machine has cores (3-rank jobs on 2 cores): mpirun
# then does not know it is oversubscribed, and busy-polling ranks slow each other down badly.
os.environ["OMPI_MCA_mpi_yield_when_idle"] = "1"

# the short cycle of the folder tests, with its own seed and a slower cycle
JOB = open(os.path.join(source, "tests", "jobs", "short-cycle.toml")).read()
for old, new in (("seed = 5", "seed = 7"), ("period = 40.0", "period = 60.0")):
    assert old in JOB, old
    JOB = JOB.replace(old, new)
job = os.path.join(work, "batch.toml")
open(job, "w").write(JOB)
IGNORE = ["--ignore", "checkpoint-step*", "--ignore", "slurm-*", "--ignore", "pardem.sbatch"]


def submit(*args, env=None):
    r = subprocess.run([os.path.join(tools, "pardem-submit"), job, "--binary", binary, "--time", "00:10:00"] + list(args),
                       capture_output=True, text=True, env=env)
    print(r.stdout + r.stderr, end="", flush=True)
    if r.returncode != 0:
        check(False, "pardem-submit %s" % " ".join(args))
        return None
    return r.stdout.split()[-1]


def read(path):
    return open(path).read() if os.path.exists(path) else ""


def wait_log(path, pattern, timeout=600):
    """Waits until the log matches the regular expression; returns the match (None at the timeout:
    a bound for a failure only, no step of the test races it)."""
    t0 = time.time()
    while time.time() - t0 < timeout:
        m = re.search(pattern, read(path))
        if m:
            return m
        time.sleep(0.2)
    print("timeout waiting for %r in %s:\n%s" % (pattern, path, read(path)[-3000:]))
    return None


def job_field(job_id, key):
    r = subprocess.run(["scontrol", "show", "job", "-o", job_id], capture_output=True, text=True)
    m = re.search(r"\b%s=(\S+)" % key, r.stdout)
    return m.group(1) if m else ""


def wall(log):
    """The wall time of each pardem-mpi segment in a log ('done: ... in X s wall', or the
    interrupted segments' time from their start to the signal)."""
    return [float(x) for x in re.findall(r"done: \d+ steps in ([0-9.]+) s wall", log)]


def compare(a, b, *extra):
    r = subprocess.run([os.path.join(tools, "compare-outputs"), a, b] + IGNORE + list(extra), capture_output=True, text=True)
    print(r.stdout.strip().splitlines()[-1] if r.stdout.strip() else r.stderr)
    return r.returncode == 0


def rank_pids(job_id):
    pids = []
    for p in glob.glob("/proc/[0-9]*"):
        try:
            if open(p + "/comm").read().strip() != "pardem-mpi":
                continue
            if ("SLURM_JOB_ID=%s\0" % job_id).encode() in open(p + "/environ", "rb").read():
                pids.append(int(os.path.basename(p)))
        except OSError:
            pass
    return sorted(pids)


def step_of(checkpoint):
    with h5py.File(checkpoint) as f:
        return int(f["state"].attrs["step"])


# The uninterrupted run (the local runner: the same task, no Slurm).
ref = os.path.join(work, "ref")
t0 = time.time()
r = subprocess.run([os.path.join(tools, "pardem-submit"), job, "--binary", binary, "--local", "--ranks", "2",
                    "--output", ref], capture_output=True, text=True)
ref_wall = time.time() - t0
if r.returncode != 0:
    print(r.stdout[-3000:] + r.stderr[-3000:])
check(r.returncode == 0 and os.path.exists(os.path.join(ref, "checkpoint-unload.h5")),
      "uninterrupted run (pardem-submit --local, 2 ranks): %.1f s, pardem-mpi %s s" % (ref_wall, wall(r.stdout)))

# 1. The chain: cut twice on 2 ranks (a stop step, then a real USR1 while held), continued on 3.
CUT1, HOLD2 = 3000, 4500
STOPS = "checkpoint.stop_at_steps=[%d]" % CUT1
chain = os.path.join(work, "chain")
t0 = time.time()
j1 = submit("--ranks", "2", "--chain", "2", "--set", STOPS, "--output", chain,
            env=dict(os.environ, PARDEM_TEST_HOLD=str(HOLD2)))
log1 = os.path.join(chain, "slurm-%s.out" % j1)
m = wait_log(log1, r"pardem-mpi exited with status (\d+)")
check(m is not None and m.group(1) == "75" and "stopped at step %d (checkpoint.stop_at_steps)" % CUT1 in read(log1),
      "link 1 (job %s) stops at step %d: checkpoint, exit 75" % (j1, CUT1))
m = wait_log(log1, r"link 2 submitted as job (\d+)")
check(m is not None, "link 1 exits 75 and submits link 2 (afterany)")
if not m:
    finish()
j2 = m.group(1)
check("afterany:%s" % j1 in job_field(j2, "Dependency") or job_field(j2, "JobState") != "PENDING",
      "link 2 depends on link 1 (afterany)")
log2 = os.path.join(chain, "slurm-%s.out" % j2)
check(wait_log(log2, r"test hold: holding after step %d" % HOLD2) is not None, "link 2 (job %s) runs, held at step %d" % (j2, HOLD2))
subprocess.run(["scancel", "--signal=USR1", "-b", j2])
m = wait_log(log2, r"pardem-mpi exited with status (\d+)")
check(m is not None and m.group(1) == "75" and "forwarding it to mpirun" in read(log2) and
      "stopped by signal 10 (SIGUSR1) at step %d" % (HOLD2 + 1) in read(log2),
      "link 2: USR1 through the batch script's trap to mpirun, checkpoint at step %d, exit 75" % (HOLD2 + 1))
segments = [j1, j2]
m = wait_log(log2, r"links are used up")
check(m is not None and "submitted as job" not in read(log2), "after --chain 2 links, nothing more is submitted")
j3 = submit("--ranks", "3", "--until-done", "--resume", "--set", STOPS, "--output", chain)
segments.append(j3)
log3 = os.path.join(chain, "slurm-%s.out" % j3)
check(wait_log(log3, r"pardem.sbatch: done") is not None, "link 3 (job %s, 3 ranks, --resume) runs to the end" % j3)
chain_wall = time.time() - t0
logs = [read(os.path.join(chain, "slurm-%s.out" % j)) for j in segments]
starts = [re.search(r"--restart latest: \S+ \(step (\d+)\)", l) for l in logs]
starts = [int(x.group(1)) if x else None for x in starts]
print("chain: jobs %s, ranks 2, 2, 3; restarts at steps %s; segment lines:" % (segments, starts))
for l in logs:
    print("  " + " | ".join(x for x in l.splitlines() if x.startswith("pardem.sbatch: job") or "stopped" in x or x.startswith("done:")))
print("chain segments (Slurm RunTime): %s" % ", ".join("job %s %s" % (j, job_field(j, "RunTime")) for j in segments))
print("chain wall time %.1f s (submission to done, 3 jobs) against %.1f s uninterrupted" % (chain_wall, ref_wall))
check(starts == [None, CUT1, HOLD2 + 1], "link 1 fresh, link 2 continues from step %d, link 3 from step %d (got %s)"
      % (CUT1, HOLD2 + 1, starts))
# (the chain ran with --set checkpoint.stop_at_steps, which the time series records)
check(compare(ref, chain, "--skip-attribute", "job_overrides"), "chained run (2, 2, 3 ranks) is bitwise the uninterrupted run, dataset by dataset")

# 2. An array over three mu values.
arr = os.path.join(work, "array")
ja = submit("--ranks", "1", "--until-done", "--array", "contact.mu=0,0.01,0.1", "--output", arr)
for k in range(3):
    check(wait_log(os.path.join(arr, "slurm-%s_%d.out" % (ja, k)), r"pardem.sbatch: (done|stopped.*)") is not None and
          "pardem.sbatch: done" in read(os.path.join(arr, "slurm-%s_%d.out" % (ja, k))), "array task %d done" % k)
folders = sorted(n for n in os.listdir(arr) if os.path.isdir(os.path.join(arr, n)))
print("array folders: %s" % folders)
check(folders == ["contact.mu=0", "contact.mu=0.01", "contact.mu=0.1"], "three folders <output>/contact.mu=<value>/")
for n in folders:
    d = os.path.join(arr, n)
    with h5py.File(os.path.join(d, "timeseries.h5")) as f:
        overrides = f.attrs["job_overrides"]
        overrides = overrides.decode() if isinstance(overrides, bytes) else str(overrides)
        phases = f["phase"][()]
    check(os.path.exists(os.path.join(d, "checkpoint-unload.h5")) and phases[-1] == 4 and overrides.strip() == n,
          "%s: complete (last phase's checkpoint, time series to the end, run with --set %s)" % (n, overrides.strip()))
s = subprocess.run([os.path.join(tools, "pardem-summary"), arr, "--json"], capture_output=True, text=True)
check(s.returncode == 0 and s.stdout.count('"run"') == 3, "tools/pardem-summary summarises the array's folder")

# 3. SIGKILL of a rank (held after its checkpoint of step 3000): the chain stops, a resubmission
# continues from that checkpoint.
kill = os.path.join(work, "kill")
jk = submit("--ranks", "2", "--chain", "3", "--output", kill, env=dict(os.environ, PARDEM_TEST_HOLD="3000"))
logk = os.path.join(kill, "slurm-%s.out" % jk)
check(wait_log(logk, r"test hold: holding after step 3000") is not None and
      "checkpoint-step000000003000.h5 (periodic" in read(logk), "job %s holds after its second periodic checkpoint" % jk)
pids = rank_pids(jk)
check(len(pids) == 2, "the job's two ranks found (%s)" % pids)
if pids:
    os.kill(pids[-1], signal.SIGKILL)
m = wait_log(logk, r"pardem.sbatch: stopped with status (\d+)")
check(m is not None and "submitted as job" not in read(logk), "SIGKILL: the script stops (status %s), submits nothing" % (m.group(1) if m else "?"))
written = re.findall(r"checkpoint (\S+\.h5) \(", read(logk))
last_step = max(step_of(p) for p in written if os.path.exists(p)) if written else -1
jr = submit("--ranks", "2", "--until-done", "--resume", "--output", kill)
logr = os.path.join(kill, "slurm-%s.out" % jr)
check(wait_log(logr, r"pardem.sbatch: (done|stopped)") is not None and "pardem.sbatch: done" in read(logr), "resubmitted job %s runs to the end" % jr)
m = re.search(r"--restart latest: \S+ \(step (\d+)\)", read(logr))
print("killed after step %s's checkpoint; resumed from step %s" % (last_step, m.group(1) if m else None))
check(m is not None and int(m.group(1)) == last_step == 3000, "resumed from the last checkpoint written before the kill (step 3000)")
check("taking over the lock of a run that no longer runs (host %s" % socket.gethostname() in read(logr),
      "the killed run's lock is taken over with a message")
check(compare(ref, kill), "killed and resumed run is bitwise the uninterrupted run (nothing lost)")

# 4. Two runs into one folder (the first held after step 1500 until the test releases it).
two = os.path.join(work, "two")
release = os.path.join(work, "release-two")
env = dict(os.environ, PARDEM_TEST_HOLD="1500:" + release)
jx = submit("--ranks", "1", "--output", two, env=env)
check(wait_log(os.path.join(two, "slurm-%s.out" % jx), r"test hold: holding after step 1500") is not None, "first job %s runs" % jx)
jy = submit("--ranks", "1", "--resume", "--output", two)
logy = os.path.join(two, "slurm-%s.out" % jy)
m = wait_log(logy, r"pardem.sbatch: stopped with status (\d+)")
lines = [l for l in read(logy).splitlines() if "error:" in l]
print("\n".join(lines))
holder = dict(x.split("=", 1) for x in read(os.path.join(two, "pardem.lock")).split())
check(m is not None and m.group(1) == "5", "second job %s: exit status 5" % jy)
check(any("is in use by another run (host %s, pid %s, Slurm job %s" % (socket.gethostname(), holder.get("pid"), jx) in l
          for l in lines), "the refusal names the first run's host, pid and Slurm job")
check(job_field(jx, "JobState") == "RUNNING", "it came while the first job ran")
open(release, "w").close()
check(wait_log(os.path.join(two, "slurm-%s.out" % jx), r"pardem.sbatch: (done|stopped)") is not None and
      "pardem.sbatch: done" in read(os.path.join(two, "slurm-%s.out" % jx)), "the first job finishes undisturbed")
finish()
