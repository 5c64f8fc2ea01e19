#!/usr/bin/python3
"""Grid against METIS on an inhomogeneous scene (tools/bench/jobs/slab-gas.toml): the counted
force-loop work imbalance (max/mean pair-list entries over ranks) on 4 ranks over the run, the
cost of the rebalances (repartition + migration + rebuild), and the wall time on 2 ranks,
interleaved grid / METIS (min / median / max; the machine is shared and noisy).

The starting state: N = 50000 spheres (radii uniform in [0.9, 1.1], seed 14) on a jittered
simple cubic lattice (spacing L/50) filling x in [0, 0.4 L) of a cubic box of side L set by the
overall volume fraction 0.12, velocities normal with rms speed 0.3, no rotation.
usage: tools/bench/metis_scene.py [--ranks 4] [--wall-ranks 2] [--repeats 3] [--wall-duration 10]
       [--work DIR] [--out tools/bench/results/metis-scene]"""
import argparse
import json
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BINARY = [os.path.join(ROOT, "build/bin/pardem-mpi")]  # --binary
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from halo_scaling import env  # noqa: E402


def write_state(path, n_side=(20, 50, 50), phi=0.12, v_rms=0.3, seed=14):
    rng = np.random.default_rng(seed)
    n = n_side[0] * n_side[1] * n_side[2]
    radius = rng.uniform(0.9, 1.1, n)
    L = (np.sum(4.0 / 3.0 * np.pi * radius ** 3) / phi) ** (1.0 / 3.0)
    a = L / n_side[1]  # lattice spacing: 2.2 (largest diameter) + room for the jitter
    assert a > 2.2 + 0.2, a
    i, j, k = np.meshgrid(*[np.arange(m) for m in n_side], indexing="ij")
    pos = (np.stack([i.ravel(), j.ravel(), k.ravel()], axis=1) + 0.5) * a + rng.uniform(-0.1, 0.1, (n, 3))
    vel = rng.normal(0.0, v_rms / np.sqrt(3.0), (n, 3))
    with open(path, "w") as f:
        f.write("# box %.17g %.17g %.17g\n" % (L, L, L))
        f.write("id,radius,x,y,z,vx,vy,vz,wx,wy,wz\n")
        for q in range(n):
            f.write("%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,0,0,0\n" % (q, radius[q], *pos[q], *vel[q]))
    return n, L


def run(work, ranks, out, extra):
    cmd = ["mpirun", "-np", str(ranks), BINARY[0], "slab-gas.toml",
           "--output", out, "--overwrite"] + extra
    r = subprocess.run(cmd, cwd=work, capture_output=True, text=True, env=env())
    if r.returncode != 0:
        sys.exit("failed: %s\n%s" % (" ".join(cmd), (r.stdout + r.stderr)[-3000:]))
    text = r.stdout
    b = re.search(r"balance: .* over ranks ([0-9.]+) over the run, ([0-9.]+) at the last rebuild, ([0-9.]+) at worst; "
                  r"(\d+) rebalances \(([0-9.]+) s, (\d+) particles moved\)", text)
    d = re.search(r"done: (\d+) steps in ([0-9.]+) s wall, .* (\d+) rebuilds", text)
    g = re.search(r"ghosts per rank (\d+) / ([0-9.]+) / (\d+).*up to (\d+) neighbor ranks, ([0-9.]+) bytes", text)
    return dict(imbalance_run=float(b.group(1)), imbalance_last=float(b.group(2)), imbalance_worst=float(b.group(3)),
                rebalances=int(b.group(4)), rebalance_s=float(b.group(5)), moved=int(b.group(6)),
                steps=int(d.group(1)), wall=float(d.group(2)), rebuilds=int(d.group(3)),
                ghosts_mean=float(g.group(2)), bytes_per_step=float(g.group(5)))


KINDS = {"grid": ['--set', 'decomposition.kind="grid"'], "metis": [],
         # a rebalance at every rebuild: what one repartition + migration costs
         "metis-forced": ["--set", "decomposition.rebalance_threshold=1.0"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ranks", type=int, default=4)
    ap.add_argument("--wall-ranks", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--wall-duration", type=float, default=10.0)
    ap.add_argument("--work", default="/tmp/bench-work/metis-scene")
    ap.add_argument("--configs", default="grid,metis,metis-forced", help="of %s (counted work)" % ",".join(KINDS))
    ap.add_argument("--binary", default=BINARY[0], help="the pardem-mpi to run (default build/bin/pardem-mpi)")
    ap.add_argument("--out", default=os.path.join(ROOT, "tools/bench/results/metis-scene"))
    args = ap.parse_args()
    BINARY[0] = os.path.abspath(args.binary)
    os.makedirs(args.work, exist_ok=True)
    shutil.copy(os.path.join(ROOT, "tools/bench/jobs/slab-gas.toml"), args.work)
    n, L = write_state(os.path.join(args.work, "slab-gas.csv"))
    timed = {k: KINDS[k] for k in ("grid", "metis")}
    res = {"n": n, "box": L, "work": {}, "wall": {k: [] for k in timed}}
    for kind in args.configs.split(","):  # counted work: no timing, any load
        res["work"][kind] = run(args.work, args.ranks, "w-" + kind, KINDS[kind])
        print(kind, res["work"][kind], flush=True)
    short = ["--set", "phase.expand.duration=%g" % args.wall_duration]
    for rep in range(args.repeats):  # interleaved: grid, metis, grid, metis, ...
        for kind, extra in timed.items():
            res["wall"][kind].append(run(args.work, args.wall_ranks, "t-" + kind, extra + short))
            print(rep, kind, res["wall"][kind][-1]["wall"], flush=True)
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    with open("/proc/loadavg") as f:
        load = f.read().split()[:3]
    lines = ["# Grid against METIS on the expanding slab (tools/bench/jobs/slab-gas.toml)", "",
             "Machine: %s (%s, nproc %d, load average at the end %s); shared: another pardem-mpi uses one core." %
             (cpu, platform.node(), os.cpu_count(), " ".join(load)),
             "Command: `tools/bench/metis_scene.py --ranks %d --wall-ranks %d --repeats %d --wall-duration %g --configs %s`"
             ". N = %d, box %.4g." % (args.ranks, args.wall_ranks, args.repeats, args.wall_duration, args.configs, n, L),
             "",
             "Force-loop work (pair-list entries per rank, counted not timed) on %d ranks, the whole run "
             "(duration 40):" % args.ranks, "",
             "| decomposition | max/mean over the run | at worst (a rebuild) | at the end | rebalances | their cost (s, all) "
             "| per rebalance (s) | particles moved | rebuilds | ghosts per rank | bytes per step |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for kind, w in res["work"].items():
        per = w["rebalance_s"] / w["rebalances"] if w["rebalances"] else 0.0
        lines.append("| %s | %.3f | %.3f | %.3f | %d | %.2f | %.3f | %d | %d | %.0f | %.0f |" % (
            kind, w["imbalance_run"], w["imbalance_worst"], w["imbalance_last"], w["rebalances"], w["rebalance_s"], per,
            w["moved"], w["rebuilds"], w["ghosts_mean"], w["bytes_per_step"]))
    lines += ["", "Wall time on %d ranks, duration %g, %d interleaved repeats (s):" %
              (args.wall_ranks, args.wall_duration, args.repeats), "",
              "| decomposition | min | median | max | max/mean work over the run |", "|---|---:|---:|---:|---:|"]
    for kind, runs in res["wall"].items():
        if not runs:
            continue
        t = sorted(r["wall"] for r in runs)
        lines.append("| %s | %.2f | %.2f | %.2f | %.3f |" % (kind, t[0], statistics.median(t), t[-1],
                                                            runs[0]["imbalance_run"]))
    report = "\n".join(lines) + "\n"
    print(report)
    open(args.out + ".md", "w").write(report)
    json.dump(res, open(args.out + ".json", "w"), indent=1)


if __name__ == "__main__":
    main()
