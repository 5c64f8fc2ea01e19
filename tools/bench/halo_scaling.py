#!/usr/bin/python3
"""Halo volume and messages per rank against the rank count: measured (pardem-mpi on the paper's
packing, 1..8 ranks, oversubscribed on this machine: sizes, not times) and modelled, and the
weak and strong scaling this predicts on a cluster (docs/performance.md).

Model. A rank of a px x py x pz Cartesian grid owns a cuboid l_a = L_a / p_a; along every cut axis
it holds ghosts in a layer h = 2 r_max + skin on both sides (axes that are not cut are periodic
within the rank: no ghosts). With particle density n = N / V:
    ghosts per rank  G = n [ prod_a (l_a + 2 h [p_a > 1]) - prod_a l_a ]
    messages per step = 2 x (neighbor ranks): 2 (slabs), up to 26 x 2 (3-D grid)
    bytes per step    = G x 120 (position and the four velocity vectors of a ghost, with friction)
Time per step on P ranks (per-particle and per-ghost costs measured here; latency assumed):
    T = (N/P) c_p + G (c_g + c_dup) + 2 nbr t_lat + t_allreduce log2(P)
c_p: step time per owned particle on 1 rank; c_g: pack/send/unpack per ghost; c_dup: the pair work
a ghost adds (pairs across ranks are computed on both sides, ~half a particle's contacts).

With --kinds grid,metis every rank count runs once per decomposition kind, and only the halo
table is written (ghosts per rank and bytes per step, grid against METIS; the model is the grid's).

usage: tools/bench/halo_scaling.py [--packing CSV|CHECKPOINT.h5] [--ranks 1,2,3,4,6,8] [--steps 300] [--kinds grid]
"""
import argparse
import json
import math
import os
import re
import subprocess
import sys

from pardem_tools.mpienv import env  # tools/bench/pardem_tools: a link to tools/pardem_tools

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BINARY = [os.path.join(ROOT, "build/bin/pardem-mpi")]  # --binary



def packing(path):
    """The packing: prepared by tools/bench/peers.py (cached) or given."""
    if path:
        return path
    import glob
    hits = sorted(glob.glob("/tmp/bench-work/peers/prep/n9261-*/out/particles-relax.csv"))
    if hits:
        return hits[0]
    subprocess.run([os.path.join(ROOT, "tools/bench/peers.py"), "--steps", "100", "--repeats", "1", "--ranks", "1",
                    "--codes", "pardem"], check=True, env=env())
    return sorted(glob.glob("/tmp/bench-work/peers/prep/n9261-*/out/particles-relax.csv"))[0]


def box_of(path):
    """The box of a particle CSV (its header line) or of a pardem-mpi checkpoint (.h5)."""
    if path.endswith(".h5"):
        import h5py
        with h5py.File(path, "r") as f:
            for name in ("/", "/state"):
                if "box" in f[name].attrs:
                    return [float(x) for x in f[name].attrs["box"]]
        sys.exit("%s: no box attribute" % path)
    return [float(x) for x in open(path).readline().split()[2:5]]


def job(csv, steps):
    text = open(os.path.join(ROOT, "jobs/uniaxial.toml")).read()
    head = text[: text.index("[[phase]]")].replace("progress_seconds = 10.0", "progress_seconds = 0.0")
    head = re.sub(r"(?ms)^\[particles\].*?(?=^\[contact\])", '[particles]\nstart_from = "%s"\ndensity = 2000.0\n\n' % csv, head)
    return head + ('[[phase]]\nname = "bench"\nkind = "deform"\ndirection = [0.0, 0.0, 1.0]\nvolume_fraction_max = 0.82\n'
                   'period = 2500.0\ntau_end = %.10f\n' % (steps * 0.0092025057017632 / 2500.0))


def model(L, n_particles, h, dims):
    V = L[0] * L[1] * L[2]
    n = n_particles / V
    l = [L[a] / dims[a] for a in range(3)]
    grown = 1.0
    for a in range(3):
        grown *= l[a] + (2 * h if dims[a] > 1 else 0.0)
    return n * (grown - l[0] * l[1] * l[2])


def measure(work, p, kind, box):
    """One run on p ranks with decomposition `kind`: its halo and memory figures."""
    cmd = ["mpirun", "-np", str(p), BINARY[0], "job.toml", "--output", "out",
           "--overwrite", "--set", 'decomposition.kind="%s"' % kind]
    out = subprocess.run(cmd, cwd=work, capture_output=True, text=True, env=env()).stdout
    grid = re.search(r"cartesian (\d+) x (\d+) x (\d+)", out)
    dims = [int(x) for x in grid.groups()] if grid else None
    n = int(re.search(r"N = (\d+)", out).group(1))
    rmax = float(re.search(r"radii \[[0-9.]+, ([0-9.]+)\]", out).group(1))
    skin = float(re.search(r"neighbor skin ([0-9.]+)", out).group(1))
    g = re.search(r"ghosts per rank (\d+) / ([0-9.]+) / (\d+).*up to (\d+) neighbor ranks, ([0-9.]+) bytes", out)
    t = re.search(r"done: (\d+) steps in ([0-9.]+) s wall", out)
    halo_s = float(re.search(r"halo ([0-9.]+)/([0-9.]+)", out).group(2))
    mem = re.search(r"memory: max resident ([0-9.]+) MB per rank", out)
    bal = re.search(r"over ranks ([0-9.]+) over the run", out)
    layout = re.search(r"decomposition (cartesian [0-9 x]+|metis [^,]*?cells per rank\))", out).group(1)
    r = dict(ranks=p, kind=kind, layout=layout, dims=dims, n=n, ghosts_min=int(g.group(1)),
             ghosts_mean=float(g.group(2)), ghosts_max=int(g.group(3)), neighbors=int(g.group(4)),
             bytes_per_step=float(g.group(5)), model=model(box, n, 2 * rmax + skin, dims) if dims else float("nan"),
             steps=int(t.group(1)), wall=float(t.group(2)), halo_s=halo_s, rss_mb=float(mem.group(1)),
             work_imbalance=float(bal.group(1)))
    print("P = %d (%s): ghosts/rank %.0f (model %.0f), %d neighbors, %.0f B/step, work max/mean %.3f" %
          (p, layout, r["ghosts_mean"], r["model"], r["neighbors"], r["bytes_per_step"], r["work_imbalance"]),
          flush=True)
    return r


def write_report(args, lines, rows):
    report = "\n".join(lines) + "\n"
    print(report)
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    open(args.out + ".md", "w").write(report)
    json.dump(rows, open(args.out + ".json", "w"), indent=1)


def kinds_report(args, csv, box, rows):
    lines = ["# Halo of pardem-mpi: grid against METIS", "",
             "Packing: %s (N = %d, box %.4g x %.4g x %.4g), `tools/bench/halo_scaling.py --ranks %s --steps %d "
             "--kinds %s`; sizes, not times (oversubscribed)." % (csv, rows[0]["n"], *box, args.ranks, args.steps,
                                                                 args.kinds), "",
             "| ranks | decomposition | ghosts per rank (min / mean / max) | grid model | neighbor ranks (max) "
             "| bytes sent per step (busiest rank) | work max/mean | max RSS per rank (MB) |",
             "|---:|---|---|---:|---:|---:|---:|---:|"]
    for r in rows:
        lines.append("| %d | %s | %d / %.0f / %d | %s | %d | %.0f | %.3f | %.0f |" % (
            r["ranks"], r["layout"], r["ghosts_min"], r["ghosts_mean"], r["ghosts_max"],
            "%.0f" % r["model"] if r["dims"] else "-", r["neighbors"], r["bytes_per_step"], r["work_imbalance"],
            r["rss_mb"]))
    write_report(args, lines, rows)


def predict(n_total, p, density, cost, latency):
    """(time per step, ghosts per rank, grid) of N = n_total on p ranks: a cubic box of the paper's
    density, the grid as choose_dims would pick it (slabs, then pencils, then cubes); None if no
    grid fits. cost: the measured c_p, c_g, c_dup."""
    side = (n_total / density) ** (1.0 / 3.0)
    best = None
    for px in range(1, p + 1):
        if p % px:
            continue
        for py in range(1, p // px + 1):
            if (p // px) % py:
                continue
            d = [px, py, p // px // py]
            if any(side / d[a] < 2.6 for a in range(3) if d[a] > 1):
                continue
            g = model([side] * 3, n_total, 2.5, d)
            if best is None or g < best[0]:
                best = (g, d)
    if best is None:
        return None
    g, d = best
    c_p, c_g, c_dup = cost
    nbr = 3 ** sum(1 for x in d if x > 1) - 1
    t = n_total / p * c_p + g * (c_g + c_dup) + 2 * nbr * latency + 2 * latency * math.log2(max(p, 1))
    return t, g, d


def scaling_lines(density, cost, latency):
    """The predicted strong and weak scaling tables."""
    lines = ["Predicted strong scaling (parallel efficiency = T(1) / (P T(P))):", "",
             "| N | P = 1 | 8 | 64 | 512 | 4096 |", "|---:|---:|---:|---:|---:|---:|"]
    for n_total in (1e6, 1e7, 1e8):
        t1 = predict(n_total, 1, density, cost, latency)[0]
        cells = []
        for p in (1, 8, 64, 512, 4096):
            r = predict(n_total, p, density, cost, latency)
            cells.append("n/a" if r is None else "%.2f" % (t1 / (p * r[0])))
        lines.append("| %.0e | %s |" % (n_total, " | ".join(cells)))
    lines += ["", "Predicted weak scaling (efficiency = T(P=1) / T(P) at fixed N/P):", "",
              "| N/P | P = 8 | 64 | 512 | 4096 |", "|---:|---:|---:|---:|---:|"]
    for per in (1e4, 1e5, 1e6):
        t1 = per * cost[0]
        cells = []
        for p in (8, 64, 512, 4096):
            r = predict(per * p, p, density, cost, latency)
            cells.append("n/a" if r is None else "%.2f" % (t1 / r[0]))
        lines.append("| %.0e | %s |" % (per, " | ".join(cells)))
    return lines


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--packing")
    ap.add_argument("--ranks", default="1,2,3,4,6,8")
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--binary", default=BINARY[0], help="the pardem-mpi to run (default build/bin/pardem-mpi)")
    ap.add_argument("--out", default=os.path.join(ROOT, "tools/bench/results/halo-scaling"))
    ap.add_argument("--latency", type=float, default=2e-6, help="assumed network latency per message (s)")
    ap.add_argument("--kinds", default="grid", help="decomposition kinds, e.g. grid,metis (then: the halo table only)")
    args = ap.parse_args()
    BINARY[0] = os.path.abspath(args.binary)
    csv = packing(args.packing)
    box = box_of(csv)
    work = "/tmp/bench-work/halo"
    os.makedirs(work, exist_ok=True)
    open(os.path.join(work, "job.toml"), "w").write(job(csv, args.steps))
    kinds = args.kinds.split(",")
    rows = [measure(work, p, kind, box) for p in [int(x) for x in args.ranks.split(",")] for kind in kinds]
    if kinds != ["grid"]:
        return kinds_report(args, csv, box, rows)
    # Costs from the 1- and 2-rank runs (this machine; oversubscribed larger counts are not timed).
    one = rows[0]
    c_p = one["wall"] / one["steps"] / one["n"]
    two = next((r for r in rows if r["ranks"] == 2), None)
    c_g = (two["halo_s"] / two["steps"]) / max(two["ghosts_mean"], 1.0) if two else 5e-8
    c_dup = 0.5 * c_p  # a ghost brings about half a particle's pair work (pairs computed on both sides)
    lines = ["# Halo volume and scaling of pardem-mpi", "",
             "Packing: %s (N = %d, box %.4g x %.4g x %.4g), `tools/bench/halo_scaling.py`; h = 2 r_max + skin." %
             (csv, one["n"], *box), "",
             "| ranks | grid | ghosts per rank (min / mean / max) | model | neighbor ranks | bytes sent per step (busiest rank) | max RSS per rank (MB) |",
             "|---:|---|---|---:|---:|---:|---:|"]
    for r in rows:
        lines.append("| %d | %s | %d / %.0f / %d | %.0f | %d | %.0f | %.0f |" % (
            r["ranks"], " x ".join(map(str, r["dims"])), r["ghosts_min"], r["ghosts_mean"], r["ghosts_max"], r["model"],
            r["neighbors"], r["bytes_per_step"], r["rss_mb"]))
    lines += ["", "Costs measured here: c_p = %.3g s per particle-step (1 rank), c_g = %.3g s per ghost per step "
              "(halo time on 2 ranks / ghosts), c_dup = c_p/2; assumed latency %.1g s per message, allreduce %.1g s "
              "per doubling." % (c_p, c_g, args.latency, 2 * args.latency), ""]
    lines += scaling_lines(one["n"] / (box[0] * box[1] * box[2]), (c_p, c_g, c_dup), args.latency)
    write_report(args, lines, rows)


if __name__ == "__main__":
    main()
