#!/usr/bin/python3
"""Minimisers against damped dynamics on the paper's frictionless packing (N = 9261, w = 1.5):
force evaluations and wall time to max|F|/<f_n> < 1e-3, 1e-6, 1e-10 at phi - phi_J = 1e-1, 1e-2,
1e-3, for TAO lmvm, TAO bncg, FIRE (pardem-mpi minimize phases) and the damped dynamics of a relax
phase (tools/bench/relax_residual.cpp, one force evaluation per step).

Every method starts from the same state: START (a checkpoint; default the compressed packing of
jobs/prepared/prepare.toml, checkpoint-compress.h5: dynamic compression to v = 0.66, not relaxed)
scaled affinely to phi_J + dphi. One rank at --nice (default 10); the header records the load
average at the start and the end: wall times depend on the machine's load, evaluations are exact.

usage: tools/bench/minimize_table.py START.h5 PHI_J [--dphi 1e-1 1e-2 1e-3] [--relax-steps N]
       [--work DIR] [--nice 10] [-o tools/bench/results/minimize-table.md]
"""
import argparse
import csv
import json
import os
import subprocess
import time

from pardem_tools.mpienv import env  # tools/bench/pardem_tools: a link to tools/pardem_tools

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))

LEVELS = [1e-3, 1e-6, 1e-10]


def first_below(rows, level):
    """(evaluations, seconds) of the first row whose residual is below level, or None."""
    for ev, sec, res in rows:
        if res < level:
            return ev, sec
    return None


def minimise(a, start, phi, solver, out):
    if not os.path.exists(os.path.join(out, "minimize-min.json")):
        cmd = ["nice", "-n", str(a.nice), "mpirun", "-np", "1", a.binary, os.path.join(ROOT, "jobs/jamming/step.toml"),
               "--output", out, "--set", "particles.start_from=\"%s\"" % start,
               "--set", "phase.min.volume_fraction=%.10f" % phi, "--set", "phase.min.force_tolerance=1e-10",
               "--set", "phase.min.solver=\"%s\"" % solver, "--set", "phase.min.max_iterations=%d" % a.max_iterations]
        os.makedirs(out, exist_ok=True)
        with open(out + ".log", "w") as log:
            subprocess.run(cmd, cwd=ROOT, env=env(), stdout=log, stderr=subprocess.STDOUT, check=True)
    rows = []
    with open(os.path.join(out, "minimize-min.csv")) as f:
        for r in csv.DictReader(f):
            rows.append((int(r["evaluations"]), float(r["wall_seconds"]), float(r["residual"])))
    with open(os.path.join(out, "minimize-min.json")) as f:
        summary = json.load(f)
    return rows, summary


def relax(a, start, phi, out):
    path = out + ".csv"
    if not os.path.exists(path):
        cmd = ["nice", "-n", str(a.nice), "mpirun", "-np", "1", a.relax_binary, os.path.join(ROOT, "jobs/jamming/step.toml"),
               "%.10f" % phi, str(a.relax_steps), "10", "particles.start_from=\"%s\"" % start]
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path + ".tmp", "w") as f:
            subprocess.run(cmd, cwd=ROOT, env=env(), stdout=f, check=True)
        os.rename(path + ".tmp", path)
    rows = []
    with open(path) as f:
        for line in f:
            k, sec, res = line.split(",")
            rows.append((int(k), float(sec), float(res)))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("start")
    ap.add_argument("phi_j", type=float)
    ap.add_argument("--work", default=os.path.join(ROOT, "run/bench/minimize-table"))
    ap.add_argument("--dphi", type=float, nargs="+", default=[1e-1, 1e-2, 1e-3])
    ap.add_argument("--solvers", nargs="+", default=["lmvm", "bncg", "fire", "relax"])
    ap.add_argument("--relax-steps", type=int, default=200000)
    ap.add_argument("--nice", type=int, default=10)
    ap.add_argument("--max-iterations", type=int, default=200000)
    ap.add_argument("--binary", default=os.path.join(ROOT, "build/bin/pardem-mpi"))
    ap.add_argument("--relax-binary", default=os.path.join(ROOT, "build/bin/relax_residual"))
    ap.add_argument("-o", "--output", default=os.path.join(ROOT, "tools/bench/results/minimize-table.md"))
    a = ap.parse_args()
    phi_j = a.phi_j
    start_ck = os.path.abspath(a.start)
    import h5py
    with h5py.File(start_ck, "r") as f:
        count = len(f["particles/id"])
    work = a.work
    results = []
    load_start = os.getloadavg()[0]
    for d in a.dphi:
        phi = phi_j + d
        for solver in a.solvers:
            t0 = time.time()
            out = os.path.join(work, "%s-%.0e" % (solver, d))
            if solver == "relax":
                rows = relax(a, start_ck, phi, out)
                stop = "converged" if rows[-1][2] < 1e-10 else "stopped after %d steps" % rows[-1][0]
            else:
                rows, summary = minimise(a, start_ck, phi, solver, out)
                stop = summary["stop"]
            entry = {"dphi": d, "phi": phi, "method": solver, "stop": stop, "final_residual": rows[-1][2],
                     "levels": {}}
            for level in LEVELS:
                hit = first_below(rows, level)
                entry["levels"]["%g" % level] = hit
            results.append(entry)
            print("dphi %.0e %-5s %s (%.0f s)" % (d, solver, entry["levels"], time.time() - t0), flush=True)
    load_end = os.getloadavg()[0]
    shown = os.path.relpath(start_ck, ROOT) if start_ck.startswith(ROOT + os.sep) else os.path.join(*start_ck.split(os.sep)[-3:])
    names = {"lmvm": "TAO lmvm", "bncg": "TAO bncg", "fire": "FIRE", "relax": "damped dynamics (relax)"}
    lines = ["# Minimisers against damped dynamics (tools/bench/minimize_table.py)", "",
             "N = %d, w = 1.5, mu = 0; phi_J = %.6f; start: %s scaled affinely to phi_J + dphi; 1 rank, "
             "nice %d, %d-core machine, 1-minute load average %.1f at the start and %.1f at the end." %
             (count, phi_j, shown, a.nice, os.cpu_count(), load_start, load_end), "",
             "Each cell: force evaluations / wall seconds to reach max|F|/<f_n> below the level (damped "
             "dynamics: one evaluation per time step, dt = tc_min/50, background damping 100, gamma_n 100).", "",
             "| phi - phi_J | method | < 1e-3 | < 1e-6 | < 1e-10 | end |", "|---|---|---|---|---|---|"]
    for e in results:
        cells = []
        for level in LEVELS:
            hit = e["levels"]["%g" % level]
            cells.append("%d / %.1f s" % hit if hit else "not reached")
        lines.append("| %.0e | %s | %s | %s |" % (e["dphi"], names[e["method"]], " | ".join(cells),
                                                   "%s, residual %.2g" % (e["stop"], e["final_residual"])))
    text = "\n".join(lines) + "\n"
    os.makedirs(os.path.dirname(a.output), exist_ok=True)
    with open(a.output, "w") as f:
        f.write(text)
    with open(os.path.splitext(a.output)[0] + ".json", "w") as f:
        json.dump({"phi_J": phi_j, "count": count, "start": shown, "nice": a.nice, "load_average": [load_start, load_end],
                   "results": results}, f, indent=1)
    print(text)


if __name__ == "__main__":
    main()
