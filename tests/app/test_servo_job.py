#!/usr/bin/python3
"""Stress-controlled phases keep the same-bits promise: gas, isotropic compression to a pressure
(the servo on three axes) and triaxial loading at constant lateral stress, with friction, give
bitwise the same outputs on 1, 2, 3 and 5 ranks with the grid and with METIS (rebalancing at
every rebuild), and after a restart on another rank count from checkpoints in the middle of
each servo phase (the servo's state is in the checkpoint); the lateral stress is held; bad
servo input is refused at its file:line; a target the packing cannot reach stops with exit 3.
usage: test_servo_job.py BINARY SOURCE_DIR SCRATCH_DIR"""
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

JOB = """[job]
name = "servo"
[particles]
count = 1500
radius_mean = 1.0
polydispersity = 1.5
density = 2000.0
seed = 5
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
skin = 0.2
[output]
every = 100
progress_seconds = 0.0
[checkpoint]
every_steps = 0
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
duration = 35.0
max_strain_rate = 0.008
strain_limit = 0.3
[[phase]]
name = "load"
kind = "triaxial"
pressure = 300.0
axial_strain = 0.01
duration = 15.0
max_strain_rate = 0.008
"""
job = os.path.join(work, "servo.toml")
open(job, "w").write(JOB)
METIS = ["--set", 'decomposition.kind="metis"', "--set", "decomposition.rebalance_threshold=1.0"]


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
check(ref.returncode == 0, "1 rank: the reference runs (%s)" % ref.text[-300:].strip().replace("\n", " | "))
steps = [int(s) for s in re.findall(r"phase (?:press|load) +\S+ +(\d+) steps", ref.text)]
print("planned steps of press, load:", steps)
with h5py.File(os.path.join(work, "np1", "timeseries.h5"), "r") as f:
    phase, servo = f["phase"][()], f["stress_servo"][()]
    control, stress = f["control"][()], f["stress"][()]
load = phase == 2
err = np.abs(servo[load][:, :2] / 300.0 - 1.0).max(axis=1)
check(load.sum() > 10 and (control[load] == [1, 1, 0]).all(), "triaxial rows: x and y under stress control")
# (A fast test: axial strain 1e-2 in 15 time units, 7 times the rate of jobs/triaxial.toml, and
# readings every 10 steps: the lag is about 10 times that of the paper's run, whose record,
# tools/bench/results/triaxial-n9261.md, shows the 0.5 % bound held. Here: it settles.)
half = len(err) // 2
check(err[:3].max() < 0.05 and err[half:].max() < 2e-2 and err[half:].max() < 0.5 * err[:3].max(),
      "the lateral contact stress settles to within 2 %% of its target (first rows %.2e, second half %.2e)"
      % (err[:3].max(), err[half:].max()))
check(np.isnan(servo[phase == 0]).all() and (control[phase == 0] == 0).all(), "no servo columns in the gas phase")
check("servo gain 0.5 (bound 1)" in ref.text, "the start-up report prints the gain and its bound")

for np_ in (2, 3, 5):
    r = pardem(np_, "grid%d" % np_)
    check(r.returncode == 0 and same("np1", "grid%d" % np_), "grid on %d ranks: bitwise the 1-rank outputs" % np_)
for np_ in (2, 3, 5):
    r = pardem(np_, "metis%d" % np_, *METIS)
    check(r.returncode == 0 and "decomposition metis" in r.text and same("np1", "metis%d" % np_),
          "METIS on %d ranks (rebalancing): bitwise the 1-rank outputs" % np_)

# Restarts from the middle of each servo phase, on other rank counts: stop steps cut the run
# (exit 75), the restart continues it to the same bits.
gas_steps = int(re.search(r"phase gas +gas +(\d+) steps", ref.text).group(1))
with h5py.File(os.path.join(work, "np1", "timeseries.h5"), "r") as f:
    last_press = int(f["step"][()][phase == 1].max())
mid_press, mid_load = gas_steps + (last_press - gas_steps) // 2, last_press + 701
stops = ["--set", "checkpoint.stop_at_steps=[%d, %d]" % (mid_press, mid_load)]
cut = pardem(2, "cut", *stops)
check(cut.returncode == 75, "cut in the middle of the pressure phase at step %d (exit 75)" % mid_press)
r = pardem(3, "cut", "--restart", "latest", *stops)
check(r.returncode == 75 and "step %d" % mid_load in r.text,
      "restart on 3 ranks, cut again in the middle of the triaxial phase at step %d" % mid_load)
with h5py.File(os.path.join(work, "cut", "checkpoint-step%012d.h5" % mid_load), "r") as f:
    n = f["state"].attrs.get("driver_state_size")
check(n is not None and int(n) == 3 + 3 * 2, "the mid-phase checkpoint holds the servo's state (%s numbers)" % n)
r = pardem(1, "cut", "--restart", "latest", *stops)
check(r.returncode == 0, "restart on 1 rank to the end")
check(same("np1", "cut", "--skip-attribute", "ranks"), "the twice-restarted run ends bitwise as the uninterrupted one")


def refused(text_from, text_to, at, expect, name):
    """The job with text_from replaced by text_to is refused at the line that reads `at`."""
    text = JOB.replace(text_from, text_to)
    bad = os.path.join(work, name + ".toml")
    open(bad, "w").write(text)
    line = text.splitlines().index(at) + 1
    r = pardem(1, name, job_file=bad)
    msg = [x for x in r.text.splitlines() if "error:" in x]
    check(r.returncode == 2 and msg and ("%s:%d:" % (bad, line)) in msg[0] and expect in msg[0]
          and not os.path.exists(os.path.join(work, name)),
          "%s: exit 2 at line %d, nothing written (%s)" % (name, line, msg[0] if msg else r.text[-300:]))


refused("pressure = 300.0\nduration = 35.0", "pressure = 0.0\nduration = 35.0", "pressure = 0.0",
        "phase.press.pressure: must be > 0, got 0", "zero-pressure")
refused("duration = 35.0\n", "duration = 35.0\ngain = 1.5\n", "gain = 1.5", "phase.press.gain: 1.5 is above the servo's bound 1",
        "gain")
refused("duration = 15.0\n", "duration = 15.0\naxial_rate = 0.001\n", "duration = 15.0",
        "exactly one of 'axial_rate' and 'duration' is required, got both", "rate-and-duration")
refused("duration = 35.0\n", "duration = 35.0\nvolume_fraction = 0.6\n", "pressure = 300.0",
        "exactly one of 'volume_fraction' and 'pressure' is required, got both", "two-targets")

# A target the packing cannot reach within strain_limit: exit 3, a diagnosis, the checkpoints kept.
far = os.path.join(work, "far.toml")
open(far, "w").write(JOB.replace("pressure = 300.0\nduration = 35.0", "pressure = 1.0e7\nduration = 35.0")
                     .replace("strain_limit = 0.3", "strain_limit = 0.05"))
r = pardem(1, "far", job_file=far)
check(r.returncode == 3 and "beyond strain_limit = 0.05" in r.text and
      os.path.exists(os.path.join(work, "far", "checkpoint-gas.h5")),
      "an unreachable pressure: exit 3 with the diagnosis, checkpoint-gas.h5 kept (%s)" % r.text[-400:])
finish()
