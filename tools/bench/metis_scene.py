#!/usr/bin/python3
"""Grid against METIS on an inhomogeneous scene (tools/bench/jobs/<scene>-gas.toml): the counted
force-loop work imbalance (max/mean pair-list entries over ranks) on 4 ranks over the run, the
cost of the rebalances (repartition + migration + rebuild), and the wall time on 2 ranks,
interleaved grid / METIS (min / median / max; the machine is shared and noisy).

The starting states (deterministic), N = 50000 spheres, radii uniform in [0.9, 1.1] (seed 14),
velocities normal with rms speed 0.3, no rotation:
- slab: a jittered simple cubic lattice (spacing L/50) filling x in [0, 0.4 L) of a cubic box of
  side L set by the overall volume fraction 0.12 (volume fraction 0.30 in the slab);
- ball: the 50000 sites of a jittered simple cubic lattice (spacing 2.4) nearest to a centre at
  (0.125, 0.5, 0.5) L, a ball of radius 54.8 at volume fraction 0.31, in a cubic box of side L
  set by the overall volume fraction 0.04 (L = 174.2): off centre, so that neither the grid's
  x-slabs nor METIS's equal-cell start fit it, and it expands into the empty box.
usage: tools/bench/metis_scene.py [--scene slab|ball] [--ranks 4] [--wall-ranks 2] [--repeats 3]
       [--duration D] [--wall-duration 10] [--work DIR] [--out tools/bench/results/metis-scene]"""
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

from pardem_tools.mpienv import env  # tools/bench/pardem_tools: a link to tools/pardem_tools
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BINARY = [os.path.join(ROOT, "build/bin/pardem-mpi")]  # --binary


def write_particles(path, L, radius, pos, vel):
    with open(path, "w") as f:
        f.write("# box %.17g %.17g %.17g\n" % (L, L, L))
        f.write("id,radius,x,y,z,vx,vy,vz,wx,wy,wz\n")
        for q in range(len(radius)):
            f.write("%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,0,0,0\n" % (q, radius[q], *pos[q], *vel[q]))


def write_slab(path, n_side=(20, 50, 50), phi=0.12, v_rms=0.3, seed=14):
    rng = np.random.default_rng(seed)
    n = n_side[0] * n_side[1] * n_side[2]
    radius = rng.uniform(0.9, 1.1, n)
    L = (np.sum(4.0 / 3.0 * np.pi * radius ** 3) / phi) ** (1.0 / 3.0)
    a = L / n_side[1]  # lattice spacing: 2.2 (largest diameter) + room for the jitter
    assert a > 2.2 + 0.2, a
    i, j, k = np.meshgrid(*[np.arange(m) for m in n_side], indexing="ij")
    pos = (np.stack([i.ravel(), j.ravel(), k.ravel()], axis=1) + 0.5) * a + rng.uniform(-0.1, 0.1, (n, 3))
    vel = rng.normal(0.0, v_rms / np.sqrt(3.0), (n, 3))
    write_particles(path, L, radius, pos, vel)
    return n, L


def write_ball(path, n=50000, a=2.4, phi=0.04, centre=(0.125, 0.5, 0.5), v_rms=0.3, seed=14):
    rng = np.random.default_rng(seed)
    m = int(np.ceil((3.0 * n / (4.0 * np.pi)) ** (1.0 / 3.0))) + 3
    g = np.arange(-m, m + 1)
    i, j, k = np.meshgrid(g, g, g, indexing="ij")
    site = np.stack([i.ravel(), j.ravel(), k.ravel()], axis=1).astype(float)
    d2 = np.sum(site ** 2, axis=1)
    site = site[np.lexsort((site[:, 2], site[:, 1], site[:, 0], d2))[:n]]  # nearest first, ties by index
    radius = rng.uniform(0.9, 1.1, n)
    L = (np.sum(4.0 / 3.0 * np.pi * radius ** 3) / phi) ** (1.0 / 3.0)
    pos = (site * a + np.array(centre) * L + rng.uniform(-0.1, 0.1, (n, 3))) % L
    vel = rng.normal(0.0, v_rms / np.sqrt(3.0), (n, 3))
    write_particles(path, L, radius, pos, vel)
    return n, L


SCENES = {"slab": (write_slab, 40.0), "ball": (write_ball, 200.0)}  # writer, the job's duration


def run(work, scene, ranks, out, extra):
    cmd = ["mpirun", "-np", str(ranks), BINARY[0], scene + "-gas.toml", "--output", out, "--overwrite"] + extra
    r = subprocess.run(cmd, cwd=work, capture_output=True, text=True, env=env())
    if r.returncode != 0:
        sys.exit("failed: %s\n%s" % (" ".join(cmd), (r.stdout + r.stderr)[-3000:]))
    text = r.stdout
    b = re.search(r"balance: .* over ranks ([0-9.]+) over the run, ([0-9.]+) at the last rebuild, ([0-9.]+) at worst; "
                  r"(\d+) rebalances \(([0-9.]+) s, (\d+) particles moved\)", text)
    d = re.search(r"done: (\d+) steps in ([0-9.]+) s wall, .* (\d+) rebuilds", text)
    g = re.search(r"ghosts per rank (\d+) / ([0-9.]+) / (\d+).*up to (\d+) neighbor ranks, ([0-9.]+) bytes", text)
    t = re.search(r"time \(s, rank 0 / max over ranks\): pair [0-9.]+/([0-9.]+) neighbors [0-9.]+/([0-9.]+) "
                  r"halo [0-9.]+/([0-9.]+)", text)
    return dict(imbalance_run=float(b.group(1)), imbalance_last=float(b.group(2)), imbalance_worst=float(b.group(3)),
                rebalances=int(b.group(4)), rebalance_s=float(b.group(5)), moved=int(b.group(6)),
                steps=int(d.group(1)), wall=float(d.group(2)), rebuilds=int(d.group(3)),
                ghosts_mean=float(g.group(2)), bytes_per_step=float(g.group(5)),
                pair_s=float(t.group(1)), neighbors_s=float(t.group(2)), halo_s=float(t.group(3)))


KINDS = {"grid": ['--set', 'decomposition.kind="grid"'], "metis": [],
         # a rebalance at every rebuild (of a shorter run, --forced-duration): what one
         # repartition + migration costs
         "metis-forced": ["--set", "decomposition.rebalance_threshold=1.0"]}


def stats(values):
    t = sorted(values)
    return t[0], statistics.median(t), t[-1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", choices=sorted(SCENES), default="slab")
    ap.add_argument("--ranks", type=int, default=4)
    ap.add_argument("--wall-ranks", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--duration", type=float, default=0.0, help="of the counted runs (default: the job's)")
    ap.add_argument("--forced-duration", type=float, default=20.0, help="of the metis-forced run")
    ap.add_argument("--wall-duration", type=float, default=10.0)
    ap.add_argument("--work", default="/tmp/bench-work/metis-scene")
    ap.add_argument("--configs", default="grid,metis,metis-forced", help="of %s (counted work)" % ",".join(KINDS))
    ap.add_argument("--binary", default=BINARY[0], help="the pardem-mpi to run (default build/bin/pardem-mpi)")
    ap.add_argument("--out", default=os.path.join(ROOT, "tools/bench/results/metis-scene"))
    args = ap.parse_args()
    BINARY[0] = os.path.abspath(args.binary)
    writer, job_duration = SCENES[args.scene]
    duration = args.duration or job_duration
    job = args.scene + "-gas"
    os.makedirs(args.work, exist_ok=True)
    shutil.copy(os.path.join(ROOT, "tools/bench/jobs", job + ".toml"), args.work)
    n, L = writer(os.path.join(args.work, job + ".csv"))
    timed = {k: KINDS[k] for k in ("grid", "metis")}
    res = {"scene": args.scene, "n": n, "box": L, "duration": duration, "work": {}, "wall": {k: [] for k in timed},
           "load": {}}
    load = lambda: open("/proc/loadavg").read().split()[:3]  # noqa: E731
    res["load"]["start"] = load()
    for kind in [k for k in args.configs.split(",") if k]:  # counted work: no timing, any load
        d = args.forced_duration if kind == "metis-forced" else duration
        res["work"][kind] = run(args.work, args.scene, args.ranks, "w-" + kind,
                                KINDS[kind] + ["--set", "phase.expand.duration=%g" % d])
        res["work"][kind]["duration"] = d
        print(kind, res["work"][kind], flush=True)
    res["load"]["before_wall"] = load()
    short = ["--set", "phase.expand.duration=%g" % args.wall_duration]
    for rep in range(args.repeats):  # interleaved: grid, metis, grid, metis, ...
        for kind, extra in timed.items():
            res["wall"][kind].append(run(args.work, args.scene, args.wall_ranks, "t-" + kind, extra + short))
            print(rep, kind, res["wall"][kind][-1]["wall"], " ".join(load()), flush=True)
    res["load"]["end"] = load()
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    lines = ["# Grid against METIS on the %s scene (tools/bench/jobs/%s.toml)" % (args.scene, job), "",
             "Machine: %s (%s, nproc %d); load average (1, 5, 15 min) at the start %s, before the timed runs %s, "
             "at the end %s." % (cpu, platform.node(), os.cpu_count(), " ".join(res["load"]["start"]),
                                 " ".join(res["load"]["before_wall"]), " ".join(res["load"]["end"])),
             "Command: `tools/bench/metis_scene.py --scene %s --ranks %d --wall-ranks %d --repeats %d --duration %g "
             "--forced-duration %g --wall-duration %g --configs %s`. N = %d, box %.4g." %
             (args.scene, args.ranks, args.wall_ranks, args.repeats, duration, args.forced_duration,
              args.wall_duration, args.configs or "\"\"", n, L)]
    if res["work"]:
        lines += ["", "Force-loop work (pair-list entries per rank, counted not timed) on %d ranks:" % args.ranks, "",
                  "| decomposition | duration | steps | max/mean over the run | at worst (a rebuild) | at the end "
                  "| rebalances | their cost (s, all) | per rebalance (s) | particles moved | rebuilds "
                  "| ghosts per rank | bytes per step |",
                  "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for kind, w in res["work"].items():
        per = w["rebalance_s"] / w["rebalances"] if w["rebalances"] else 0.0
        lines.append("| %s | %g | %d | %.3f | %.3f | %.3f | %d | %.2f | %.3f | %d | %d | %.0f | %.0f |" % (
            kind, w["duration"], w["steps"], w["imbalance_run"], w["imbalance_worst"], w["imbalance_last"],
            w["rebalances"], w["rebalance_s"], per, w["moved"], w["rebuilds"], w["ghosts_mean"],
            w["bytes_per_step"]))
    if args.repeats:
        lines += ["", "Wall time on %d ranks, duration %g, %d interleaved repeats (s, min / median / max):" %
                  (args.wall_ranks, args.wall_duration, args.repeats), "",
                  "| decomposition | wall | pair loop (max over ranks) | neighbors | halo | rebalances "
                  "| max/mean work over the run |", "|---|---|---|---|---|---:|---:|"]
    for kind, runs in res["wall"].items():
        if not runs:
            continue
        cols = ["%.2f / %.2f / %.2f" % stats([r[key] for r in runs]) for key in ("wall", "pair_s", "neighbors_s",
                                                                               "halo_s")]
        lines.append("| %s | %s | %d | %.3f |" % (kind, " | ".join(cols), runs[0]["rebalances"],
                                                  runs[0]["imbalance_run"]))
    report = "\n".join(lines) + "\n"
    print(report)
    open(args.out + ".md", "w").write(report)
    json.dump(res, open(args.out + ".json", "w"), indent=1)


if __name__ == "__main__":
    main()
