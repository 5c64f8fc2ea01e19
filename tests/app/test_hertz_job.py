#!/usr/bin/python3
"""Hertz-Mindlin jobs (contact.model = "hertz_mindlin", contact/hertz_mindlin.hpp) through the
application: a gas compressed by the stress servo to p* (the servo's stiffness from the lanes'
tangent stiffnesses) and a triaxial test; the outputs are bitwise the same on 1, 2 and 3 ranks
(grid) and with METIS, and after restarts on other rank counts from checkpoints inside the
servo phases; the elastic energy column is Hertz's (8/15) E* sqrt(R*) delta^(5/2) summed over
the contacts of a snapshot; the start-up report gives tc and dt from the impact speed; each
model's keys are refused with the other, missing material keys are named, and a minimize phase
is refused, each at file:line and key with nothing written.
usage: test_hertz_job.py BINARY SOURCE_DIR SCRATCH_DIR"""
import math
import os
import re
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

E, NU = 1.0e7, 0.3
JOB = """[job]
name = "hertz"
[particles]
count = 800
radius_mean = 1.0
polydispersity = 1.5
density = 2000.0
seed = 11
[contact]
model = "hertz_mindlin"
youngs_modulus = 1.0e7
poisson_ratio = 0.3
restitution = 0.5
impact_speed = 0.5
mu = 0.3
[damping]
translational = 100.0
rotational = 20.0
[time]
dt_over_tc = 0.02
[neighbors]
skin = 0.2
[output]
every = 100
snapshot_every = 1000
progress_seconds = 0.0
[[phase]]
name = "gas"
kind = "gas"
volume_fraction = 0.3
velocity = 0.1
duration = 2.0
[[phase]]
name = "press"
kind = "isotropic"
pressure = 300.0
duration = 60.0
max_strain_rate = 0.008
strain_limit = 0.3
[[phase]]
name = "load"
kind = "triaxial"
pressure = 300.0
axial_strain = 0.01
duration = 20.0
max_strain_rate = 0.008
"""
job = os.path.join(work, "hertz.toml")
open(job, "w").write(JOB)


def pardem(np_, out, *extra, job_file=None):
    cmd = ["mpirun", "-np", str(np_), "--oversubscribe", binary, job_file or job, "--output",
           os.path.join(work, out)] + list(extra)
    r = subprocess.run(cmd, capture_output=True, text=True)
    r.text = r.stdout + r.stderr
    return r


def same(a, b, *extra):
    d = subprocess.run([compare, os.path.join(work, a), os.path.join(work, b), "--skip-attribute", "job_overrides",
                        "--ignore", "checkpoint-step*"] + list(extra), capture_output=True, text=True)
    print(d.stdout[-1500:])
    return d.returncode == 0


ref = pardem(1, "np1")
check(ref.returncode == 0, "1 rank: the Hertz-Mindlin job runs (%s)" % ref.text[-300:].strip().replace("\n", " | "))
check("contact: Hertz-Mindlin, E 1e+07, nu 0.3" in ref.text and "impact speed 0.5" in ref.text,
      "the start-up report names the law and the impact speed that sets tc")
with h5py.File(os.path.join(work, "np1", "timeseries.h5"), "r") as f:
    phase, servo, step = f["phase"][()], f["stress_servo"][()], f["step"][()]
    eel = f["e_elastic"][()] if "e_elastic" in f else None
press_end = np.abs(servo[phase == 1][-1] / 300.0 - 1.0).max()
check(press_end < 1e-2, "the isotropic phase ends at p* = 300 within 1 %% (%.2e)" % press_end)
load = phase == 2
err = np.abs(servo[load][:, :2] / 300.0 - 1.0).max(axis=1)
check(load.sum() > 5 and err[len(err) // 2:].max() < 2e-2,
      "the servo holds the lateral stress at 300 within 2 %% in the triaxial phase's second half (%.2e)"
      % err[len(err) // 2:].max())

es = E / (2.0 * (1.0 - NU * NU))
# The elastic energy of a snapshot's contacts (ids, branch vectors, radii) against the time-series column
snaps = sorted(os.listdir(os.path.join(work, "np1", "snapshots"))) if os.path.isdir(os.path.join(work, "np1", "snapshots")) else []
snaps = [x for x in snaps if x.endswith(".h5")]
check(eel is not None and len(snaps) > 0, "a time-series elastic energy column and snapshots exist (%s)" % snaps[:3])
if eel is not None and snaps:
    with h5py.File(os.path.join(work, "np1", "snapshots", snaps[-1]), "r") as s:
        radius = np.zeros(int(s["id"][()].max()) + 1)
        radius[s["id"][()].ravel()] = s["radius"][()].ravel()
        pair, branch = s["contacts/pair"][()], s["contacts/branch"][()]
        snap_step = int(s.attrs["step"])
    ra, rb = radius[pair[:, 0]], radius[pair[:, 1]]
    delta = ra + rb - np.linalg.norm(branch, axis=1)
    energy = (8.0 / 15.0 * es * np.sqrt(ra * rb / (ra + rb)) * delta ** 2.5).sum()
    k = np.nonzero(step == snap_step)[0]
    check(len(pair) > 100 and (delta > 0).all() and len(k) == 1 and abs(energy / eel[k[0]] - 1) < 1e-9,
          "the elastic energy at step %d is Hertz's over %d contacts (%.12g, column %s)"
          % (snap_step, len(pair), energy, eel[k[0]] if len(k) else None))

# tc of the smallest pair (r_min, r_min) at v = 0.5, the closed form, and dt = tc / 50
r_min = radius[radius > 0].min()
m = 2000.0 * 4.0 / 3.0 * math.pi * r_min ** 3 / 2.0
tc = 2.8683 * (m * m / (r_min / 2 * es * es * 0.5)) ** 0.2
row = re.search(r"smallest \(\s*0\.8,\s*0\.8\)\s+(\S+)", ref.text)
dt = re.search(r"dt = (\S+) = tc_min", ref.text)
check(row and abs(float(row.group(1)) / tc - 1) < 1e-4 and dt and abs(float(dt.group(1)) / (0.02 * tc) - 1) < 1e-4,
      "tc_min is Hertz's at the impact speed (%s, closed form %.6g) and dt = tc_min / 50 (%s)"
      % (row.group(1) if row else None, tc, dt.group(1) if dt else None))
for np_ in (2, 3):
    r = pardem(np_, "grid%d" % np_)
    check(r.returncode == 0 and same("np1", "grid%d" % np_), "grid on %d ranks: bitwise the 1-rank outputs" % np_)
r = pardem(3, "metis3", "--set", 'decomposition.kind="metis"')
check(r.returncode == 0 and same("np1", "metis3"), "METIS on 3 ranks: bitwise the 1-rank outputs")

# Restarts from inside each servo phase on other rank counts: the same bits at the end.
gas_steps = int(re.search(r"phase gas +gas +(\d+) steps", ref.text).group(1))
last_press = int(step[phase == 1].max())
stops = ["--set", "checkpoint.stop_at_steps=[%d, %d]" % ((gas_steps + last_press) // 2, last_press + 301)]
cut = pardem(2, "cut", *stops)
check(cut.returncode == 75, "cut inside the pressure phase (exit 75)")
r = pardem(3, "cut", "--restart", "latest", *stops)
check(r.returncode == 75, "restart on 3 ranks, cut again inside the triaxial phase")
r = pardem(1, "cut", "--restart", "latest", *stops)
check(r.returncode == 0 and same("np1", "cut", "--skip-attribute", "ranks"),
      "the twice-restarted run ends bitwise as the uninterrupted one")


def refused(text_from, text_to, at, expect, name):
    """The job with text_from replaced by text_to is refused at the line that reads `at`."""
    text = JOB.replace(text_from, text_to)
    bad = os.path.join(work, name + ".toml")
    open(bad, "w").write(text)
    line = text.splitlines().index(at) + 1
    r = pardem(1, name, job_file=bad)
    msg = [x for x in r.text.splitlines() if "%s:%d:" % (bad, line) in x]
    check(r.returncode == 2 and msg and any(expect in x for x in msg)
          and not os.path.exists(os.path.join(work, name)),
          "%s: exit 2 at line %d, nothing written (%s)" % (name, line, msg if msg else r.text[-300:]))


refused("mu = 0.3\n", "mu = 0.3\nkn = 1.0e5\n", "kn = 1.0e5",
        'contact.kn: is not a key of contact.model = "hertz_mindlin"', "kn-with-hertz")
refused("youngs_modulus = 1.0e7\n", "", "[contact]",
        'contact.youngs_modulus: required key is missing (contact.model = "hertz_mindlin")', "no-youngs")
refused("poisson_ratio = 0.3", "poisson_ratio = 0.5", "poisson_ratio = 0.5", "contact.poisson_ratio: must be in (-1, 0.5), got 0.5", "poisson")
refused('model = "hertz_mindlin"', 'model = "hertz"', 'model = "hertz"', "must be 'linear' or 'hertz_mindlin', got 'hertz'", "unknown-model")
refused('model = "hertz_mindlin"', 'model = "linear"', "youngs_modulus = 1.0e7",
        'contact.youngs_modulus: is not a key of contact.model = "linear"', "hertz-keys-with-linear")
refused('name = "press"\nkind = "isotropic"', 'name = "press"\nkind = "minimize"', 'kind = "minimize"',
        'needs contact.model = "linear"', "minimize")
finish()
