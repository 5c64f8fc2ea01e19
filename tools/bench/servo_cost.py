#!/usr/bin/python3
"""The stress servo's cost: the same packing (a checkpoint at the servo's pressure) run for the
same number of steps (a) under triaxial stress control (kind = "triaxial": lateral stresses held
by the servo, axial strain at a rate), (b) under a prescribed strain path (kind = "deform",
uniaxial, the same axial strain in the same time) and (c) the triaxial phase of (a) with no stress
reading after the first (stress_every = 10^9: the same driver and linear axial path, the lateral
axes nearly still), interleaved a, b, c, a, b, c, ... on the same ranks. (a) / (b) is the cost of
a triaxial test against a strain-controlled one (the physics and the path's shape differ: the
lateral box expands, the axial rate is constant); (a) / (c) is the cost of the servo's readings.
Prints and writes min / median / max of the step loop's wall time (pardem-mpi's own "done: N
steps in X s wall") and the ratio of the medians, with the machine (lscpu model and flags).
--side-by-side: on a host whose speed drifts by more than the effect between runs, (a) and (b)
run at the same time on 1 rank each, one per core (taskset), then with the cores swapped; the
ratio of each simultaneous pair cancels the drift (min / median / max of the pairs' ratios).
usage: tools/bench/servo_cost.py CHECKPOINT PRESSURE [--ranks 2] [--repeats 5] [--time 200]
                                 [--side-by-side] [--binary build/bin/pardem-mpi]
                                 [--out tools/bench/results/servo-cost]
  CHECKPOINT: e.g. checkpoint-compress.h5 of jobs/triaxial.toml (isotropic at PRESSURE)."""
import argparse
import json
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from bench_common import machine, mpi_env

ROOT = Path(__file__).resolve().parents[2]

COMMON = """[job]
name = "servo-cost-{case}"
[particles]
start_from = "{start}"
density = 2000.0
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
every = 500
progress_seconds = 0.0
[checkpoint]
at_phase_end = false
"""
SERVO = """[[phase]]
name = "load"
kind = "triaxial"
pressure = {pressure}
axial_strain = {strain}
duration = {time}
"""
STRAIN = """[[phase]]
name = "load"
kind = "deform"
direction = [0.0, 0.0, 1.0]
strain_amplitude = {strain}
period = {period}
tau_end = 0.5
"""


NOREAD = SERVO + "stress_every = 1000000000\n"


def case_command(binary: str, job: Path, ranks: int, out: Path, cpu: int | None = None) -> list[str]:
    pin = ["--bind-to", "none", "taskset", "-c", str(cpu)] if cpu is not None else []
    return (["mpirun", "-np", str(ranks), "--oversubscribe"] + pin +
            [binary, str(job), "--output", str(out), "--overwrite"])


def case_result(job: Path, r) -> tuple[float, int]:
    m = re.search(r"done: (\d+) steps in ([0-9.]+) s wall", r.stdout + r.stderr)
    if r.returncode != 0 or not m:
        sys.exit(f"servo_cost: {job.name} failed ({r.returncode}):\n{(r.stdout + r.stderr)[-2000:]}")
    return float(m.group(2)), int(m.group(1))


def run_case(binary: str, job: Path, ranks: int, out: Path) -> tuple[float, int]:
    r = subprocess.run(case_command(binary, job, ranks, out), capture_output=True, text=True, env=mpi_env())
    return case_result(job, r)


def run_side_by_side(binary: str, work: Path, cases: tuple[str, str]) -> list[tuple[float, int]]:
    """The two cases at once, cases[0] on cpu 0 and cases[1] on cpu 1, 1 rank each."""
    procs = [subprocess.Popen(case_command(binary, work / f"{c}.toml", 1, work / f"out-{c}", cpu), text=True,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=mpi_env())
             for cpu, c in enumerate(cases)]
    results = []
    for c, p in zip(cases, procs):
        out, _ = p.communicate()
        results.append(case_result(work / f"{c}.toml", subprocess.CompletedProcess(p.args, p.returncode, out, "")))
    return results


def side_by_side(a, work: Path) -> None:
    ratios, seconds = [], {"servo": [], "strain": []}
    for k in range(a.repeats):
        for order in (("servo", "strain"), ("strain", "servo")):
            (t0, n0), (t1, n1) = run_side_by_side(a.binary, work, order)
            t = dict(zip(order, (t0 / n0, t1 / n1)))
            for c in t:
                seconds[c].append(t[c])
            ratios.append(t["servo"] / t["strain"])
            print(f"repeat {k + 1} servo on cpu {order.index('servo')}: servo / strain {ratios[-1]:.4f}", flush=True)
    v = sorted(ratios)
    med = statistics.median(v)
    lines = ["# The stress servo's cost, side by side (tools/bench/servo_cost.py --side-by-side)", "",
             f"Machine: {machine()}; 1 rank per case, the two cases at the same time on the two cores, "
             f"swapped each repeat; start {Path(a.checkpoint).name} (isotropic at p = {a.pressure:g}); "
             f"{a.repeats} repeats x 2 pairs; each run {a.time:g} time units to axial strain {a.strain:g}.", "",
             "| | min | median | max |", "|---|---|---|---|"]
    for c in seconds:
        w = sorted(seconds[c])
        lines.append(f"| {c} us/step | {1e6 * w[0]:.1f} | {1e6 * statistics.median(w):.1f} | {1e6 * w[-1]:.1f} |")
    lines += [f"| servo / strain, each pair | {v[0]:.4f} | **{med:.4f}** | {v[-1]:.4f} |", ""]
    text = "\n".join(lines)
    print(text)
    Path(a.out + ".md").write_text(text)
    Path(a.out + ".json").write_text(json.dumps({"machine": machine(), "mode": "side-by-side", "ratios": ratios,
                                                 "seconds_per_step": seconds, "median": med}, indent=1) + "\n")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("checkpoint")
    ap.add_argument("pressure", type=float)
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--time", type=float, default=200.0, help="time of each run (the steps follow from dt)")
    ap.add_argument("--strain", type=float, default=0.02)
    ap.add_argument("--side-by-side", action="store_true", help="servo and strain at once, one per core, 1 rank each")
    ap.add_argument("--binary", default=str(ROOT / "build/bin/pardem-mpi"))
    ap.add_argument("--out", default=str(ROOT / "tools/bench/results/servo-cost"))
    a = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="servo-cost-"))
    start = str(Path(a.checkpoint).resolve())
    jobs = {"servo": COMMON.format(case="servo", start=start) +
            SERVO.format(pressure=a.pressure, strain=a.strain, time=a.time),
            "strain": COMMON.format(case="strain", start=start) +
            STRAIN.format(strain=a.strain, period=2 * a.time),
            "noread": COMMON.format(case="noread", start=start) +
            NOREAD.format(pressure=a.pressure, strain=a.strain, time=a.time)}
    for case, text in jobs.items():
        (work / f"{case}.toml").write_text(text)
    if a.side_by_side:
        side_by_side(a, work)
        return
    seconds = {case: [] for case in jobs}
    steps = {}
    for k in range(a.repeats):
        for case in jobs:
            t, n = run_case(a.binary, work / f"{case}.toml", a.ranks, work / f"out-{case}")
            seconds[case].append(t)
            steps[case] = n
            print(f"repeat {k + 1} {case}: {n} steps in {t:.3f} s", flush=True)
    med = {c: statistics.median(v) for c, v in seconds.items()}
    lines = [f"# The stress servo's cost (tools/bench/servo_cost.py)", "",
             f"Machine: {machine()}; {a.ranks} ranks; start {Path(a.checkpoint).name} "
             f"(isotropic at p = {a.pressure:g}); {a.repeats} interleaved repeats; each run {a.time:g} time units "
             f"to axial strain {a.strain:g}.", "",
             "| case | steps | min s | median s | max s | median us/step |", "|---|---|---|---|---|---|"]
    for c in jobs:
        v = sorted(seconds[c])
        lines.append(f"| {c} | {steps[c]} | {v[0]:.3f} | {med[c]:.3f} | {v[-1]:.3f} | "
                     f"{1e6 * med[c] / steps[c]:.1f} |")
    per_step = {c: med[c] / steps[c] for c in jobs}
    ratio = per_step["servo"] / per_step["strain"]
    own = per_step["servo"] / per_step["noread"]
    lines += ["", f"triaxial (servo) / uniaxial strain-controlled, median time per step: **{ratio:.4f}** "
              f"({100 * (ratio - 1):+.2f} %)",
              f"the servo's readings (every 10 steps) / none: **{own:.4f}** ({100 * (own - 1):+.2f} %)", ""]
    text = "\n".join(lines)
    print(text)
    Path(a.out + ".md").write_text(text)
    Path(a.out + ".json").write_text(json.dumps({"machine": machine(), "ranks": a.ranks, "seconds": seconds,
                                                 "steps": steps, "ratio": ratio, "reading_ratio": own}, indent=1) + "\n")


if __name__ == "__main__":
    main()
