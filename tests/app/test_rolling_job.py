#!/usr/bin/python3
"""Rolling and torsion resistance (contact.rolling_* / torsion_*, contact/rolling_torsion.hpp) through
the application, on the linear law and on Hertz-Mindlin: the outputs are bitwise the same on 1, 2 and
3 ranks (grid) and with METIS, and after restarts on other rank counts from checkpoints in the
middle of a phase, which hold the rolling and torsion springs (contacts/rolling_spring,
torsion_spring); the resistance changes the run; a job without it writes no such datasets; a
spring without its limit, a dashpot without its spring and resistance at mu = 0 are refused at
file:line and key with nothing written.
usage: test_rolling_job.py BINARY SOURCE_DIR SCRATCH_DIR"""
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import check, finish  # noqa: E402

binary, source, work = sys.argv[1:4]
compare = os.path.join(source, "tools", "compare-outputs")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)

JOB = """[job]
name = "rolling"
[particles]
count = 600
radius_mean = 1.0
polydispersity = 1.5
density = 2000.0
seed = 3
[contact]
kn = 1.0e5
kt = 2.0e4
gamma_n = 100.0
gamma_t = 20.0
mu = 0.3
rolling_stiffness = 2.0e4
rolling_damping = 20.0
rolling_friction = 0.1
torsion_stiffness = 1.0e4
torsion_damping = 10.0
torsion_friction = 0.05
[damping]
translational = 100.0
rotational = 20.0
[time]
dt_over_tc = 0.02
[neighbors]
skin = 0.2
[output]
every = 100
progress_seconds = 0.0
[[phase]]
name = "gas"
kind = "gas"
volume_fraction = 0.3
velocity = 0.1
duration = 2.0
[[phase]]
name = "compress"
kind = "isotropic"
volume_fraction = 0.64
duration = 40.0
[[phase]]
name = "load"
kind = "deform"
direction = [0.0, 0.0, 1.0]
strain_amplitude = 0.05
period = 100.0
tau_end = 0.25
"""
HERTZ = ("kn = 1.0e5\nkt = 2.0e4\ngamma_n = 100.0\ngamma_t = 20.0\n",
         'model = "hertz_mindlin"\nyoungs_modulus = 1.0e7\npoisson_ratio = 0.3\nrestitution = 0.5\nimpact_speed = 0.5\n')


def write(name, text):
    path = os.path.join(work, name + ".toml")
    open(path, "w").write(text)
    return path


def pardem(np_, job, out, *extra):
    cmd = ["mpirun", "-np", str(np_), "--oversubscribe", binary, job, "--output", os.path.join(work, out)] + list(extra)
    r = subprocess.run(cmd, capture_output=True, text=True)
    r.text = r.stdout + r.stderr
    return r


def same(a, b, *extra):
    d = subprocess.run([compare, os.path.join(work, a), os.path.join(work, b), "--skip-attribute", "job_overrides",
                        "--ignore", "checkpoint-step*"] + list(extra), capture_output=True, text=True)
    print(d.stdout[-1500:])
    return d.returncode == 0


for law, text in (("linear", JOB), ("hertz", JOB.replace(*HERTZ))):
    job = write(law, text)
    ref = pardem(1, job, law + "-np1")
    check(ref.returncode == 0 and "rolling resistance: k_r 20000" in ref.text,
          "%s: the job runs and the report gives the resistance (%s)" % (law, ref.text[-300:].replace("\n", " | ")))
    with h5py.File(os.path.join(work, law + "-np1", "checkpoint-compress.h5"), "r") as f:
        has = "rolling_spring" in f["contacts"] and "torsion_spring" in f["contacts"]
        xr = f["contacts/rolling_spring"][()] if has else np.zeros((0, 3))
        xo = f["contacts/torsion_spring"][()] if has else np.zeros(0)
    check(has and np.abs(xr).max() > 0 and np.abs(xo).max() > 0 and len(xr) == len(xo),
          "%s: the phase-end checkpoint holds non-zero rolling and torsion springs (%d contacts)" % (law, len(xo)))
    for np_ in (2, 3):
        r = pardem(np_, job, "%s-grid%d" % (law, np_))
        check(r.returncode == 0 and same(law + "-np1", "%s-grid%d" % (law, np_)),
              "%s on %d ranks: bitwise the 1-rank outputs" % (law, np_))
    r = pardem(3, job, law + "-metis3", "--set", 'decomposition.kind="metis"')
    check(r.returncode == 0 and same(law + "-np1", law + "-metis3"), "%s, METIS on 3 ranks: bitwise" % law)
    with h5py.File(os.path.join(work, law + "-np1", "timeseries.h5"), "r") as f:
        step, phase = f["step"][()], f["phase"][()]
    mid = [int(step[phase == 1][len(step[phase == 1]) // 2]), int(step[phase == 2][len(step[phase == 2]) // 2]) + 7]
    stops = ["--set", "checkpoint.stop_at_steps=[%d, %d]" % tuple(mid)]
    cut = pardem(2, job, law + "-cut", *stops)
    r = pardem(3, job, law + "-cut", "--restart", "latest", *stops)
    r2 = pardem(1, job, law + "-cut", "--restart", "latest", *stops)
    check(cut.returncode == 75 and r.returncode == 75 and r2.returncode == 0 and
          same(law + "-np1", law + "-cut", "--skip-attribute", "ranks"),
          "%s: cut on 2 ranks, restarted on 3 and cut again, then on 1: bitwise the uninterrupted run" % law)

# Without the resistance: another run, and no rolling datasets in its checkpoints.
plain = write("plain", "\n".join(x for x in JOB.split("\n") if not x.startswith(("rolling_", "torsion_"))))
r = pardem(2, plain, "plain")
with h5py.File(os.path.join(work, "plain", "checkpoint-compress.h5"), "r") as f:
    absent = "rolling_spring" not in f["contacts"]
check(r.returncode == 0 and absent and not same("linear-np1", "plain"),
      "without the resistance: a different run, and its checkpoints have no rolling datasets")


def refused(text_from, text_to, at, expect, name):
    """The job with text_from replaced by text_to is refused at the line that reads `at`."""
    text = JOB.replace(text_from, text_to)
    bad = write(name, text)
    line = text.splitlines().index(at) + 1
    r = pardem(1, bad, name)
    msg = [x for x in r.text.splitlines() if "%s:%d:" % (bad, line) in x]
    check(r.returncode == 2 and any(expect in x for x in msg) and not os.path.exists(os.path.join(work, name)),
          "%s: exit 2 at line %d, nothing written (%s)" % (name, line, msg if msg else r.text[-300:]))


refused("rolling_friction = 0.1\n", "", "rolling_stiffness = 2.0e4",
        "contact.rolling_stiffness: needs contact.rolling_friction too", "no-limit")
refused("torsion_stiffness = 1.0e4\n", "", "torsion_damping = 10.0",
        "contact.torsion_damping: needs contact.torsion_stiffness", "damping-alone")
refused("mu = 0.3\n", "mu = 0.0\n", "rolling_stiffness = 2.0e4", "needs contact.mu > 0", "frictionless")
finish()
