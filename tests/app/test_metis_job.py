#!/usr/bin/python3
"""decomposition.kind = "metis" on real MPI ranks gives the grid's bits: a gas phase (fast
particles migrating), isotropic compression and uniaxial loading with friction, with a
rebalance forced at every rebuild (rebalance_threshold = 1.0), on 1, 2, 3 and 5 ranks, compared
with tools/compare-outputs against the grid on 1 rank; a METIS run's checkpoint restarts on
another rank count (3 -> 2) to the same bits; a bad kind is refused at its file:line.
usage: test_metis_job.py BINARY SOURCE_DIR SCRATCH_DIR"""
import os
import re
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import check, finish  # noqa: E402

binary, source, work = sys.argv[1:4]
compare = os.path.join(source, "tools", "compare-outputs")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)


JOB = """[job]
name = "metis"
[particles]
count = 800
radius_mean = 1.0
polydispersity = 1.5
density = 2000.0
seed = 11
[contact]
kn = 1.0e5
kt = 2.0e4
gamma_n = 100.0
gamma_t = 20.0
mu = 0.1
[damping]
translational = 100.0
rotational = 20.0
[time]
dt_over_tc = 0.02
[neighbors]
skin = 0.1
[decomposition]
kind = "%s"
[output]
every = 100
progress_seconds = 0.0
[[phase]]
name = "gas"
kind = "gas"
volume_fraction = 0.3
velocity = 0.1
duration = 3.0
[[phase]]
name = "compress"
kind = "isotropic"
volume_fraction = 0.64
duration = 15.0
[[phase]]
name = "load"
kind = "deform"
volume_fraction_max = 0.75
period = 40.0
tau_end = 0.1
"""
job = os.path.join(work, "metis.toml")
open(job, "w").write(JOB % "grid")
FORCE = ["--set", 'decomposition.kind="metis"', "--set", "decomposition.rebalance_threshold=1.0"]


def pardem(np, out, *extra):
    cmd = ["mpirun", "-np", str(np), "--oversubscribe", binary, job, "--output", os.path.join(work, out)] + list(extra)
    r = subprocess.run(cmd, capture_output=True, text=True)
    r.text = r.stdout + r.stderr
    return r


def same(a, b):
    d = subprocess.run([compare, os.path.join(work, a), os.path.join(work, b), "--skip-attribute", "job_overrides"],
                       capture_output=True, text=True)
    print(d.stdout[-2000:])
    return d.returncode == 0


ref = pardem(1, "grid1")
check(ref.returncode == 0 and "decomposition cartesian 1 x 1 x 1" in ref.text, "grid on 1 rank: the reference")
for np in (1, 2, 3, 5):
    r = pardem(np, "metis%d" % np, *FORCE)
    check(r.returncode == 0 and ("decomposition metis %d parts" % np) in r.text, "metis on %d ranks runs" % np)
    m = re.search(r"(\d+) rebalances \(([0-9.]+) s, (\d+) particles moved\)", r.text)
    rebuilds = int(re.search(r"(\d+) rebuilds", r.text).group(1)) if "rebuilds" in r.text else 0
    print(m.group(0) if m else r.text[-3000:], "; rebuilds", rebuilds)
    if np > 1:  # (on one rank the work is balanced: nothing to do)
        check(m and int(m.group(1)) > rebuilds // 2 and int(m.group(3)) > 0,
              "%d ranks: a rebalance at most rebuilds, particles moved" % np)
    check(same("grid1", "metis%d" % np), "metis on %d ranks: bitwise the grid's outputs" % np)

# A checkpoint of the 3-rank METIS run continues on 2 ranks (a different partition) to the same bits.
shutil.copytree(os.path.join(work, "metis3"), os.path.join(work, "restart"))
os.remove(os.path.join(work, "restart", "checkpoint-load.h5"))
r = pardem(2, "restart", "--restart", os.path.join(work, "restart", "checkpoint-compress.h5"), *FORCE)
check(r.returncode == 0, "restart of the 3-rank METIS run on 2 ranks")
check(same("grid1", "restart"), "the restarted run ends bitwise as the uninterrupted grid run")

# A bad value is refused with the key's file and line.
open(job, "w").write(JOB % "parmetis")
r = pardem(1, "bad")
line = JOB.splitlines().index('kind = "%s"') + 1
msg = [x for x in r.text.splitlines() if "error:" in x]
check(r.returncode == 2 and msg and ("%s:%d:" % (job, line)) in msg[0] and
      "decomposition.kind: must be 'grid' or 'metis', got 'parmetis'" in msg[0],
      "kind = 'parmetis': exit 2 at %s:%d (%s)" % (job, line, msg[0] if msg else r.text[-500:]))
finish()
