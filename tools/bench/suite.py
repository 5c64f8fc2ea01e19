#!/usr/bin/python3
"""The performance suite of docs/performance.md in one command: pardem-mpi, LAMMPS and LIGGGHTS
on the paper's scene at N = 9261, 74088 and 250047 (21^3, 42^3, 63^3), on 1 and 2 ranks, several
interleaved repeats each (tools/bench/peers.py does the runs), and one table with the
particle-steps per second per core (min / median / max), the ratios to each peer, the parallel
efficiency, the memory per particle and pardem-mpi's time breakdown.

usage: tools/bench/suite.py [--sizes 9261,74088,250047] [--repeats 3] [--codes pardem,lammps,liggghts]
"""
import argparse
import datetime
import json
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
# Timed steps per size (about 2e8 to 4e8 particle-steps a run) and, for the large packings, a
# shorter preparation (the speed of the loading does not depend on how long it relaxed).
STEPS = {9261: 20000, 74088: 4000, 250047: 1500}
PREP = {74088: ["phase.gas.duration=10", "phase.compress.duration=60", "phase.relax.duration=30"],
        250047: ["phase.gas.duration=10", "phase.compress.duration=60", "phase.relax.duration=30"]}


def grep(path, pattern):
    try:
        m = re.search(pattern, open(path).read(), re.M)
    except OSError:
        return None
    return m


def run_logs(n, d, memory, breakdown):
    """The memory (pardem-mpi's maximum resident set, the peers' own allocation) and pardem-mpi's
    time breakdown of each code's first run at size n, from the logs of peers.py's report d."""
    for r in d["runs"]:
        if r["repeat"] != 1 or not r.get("ok"):
            continue
        logdir = r["dir"]
        if r["code"] == "pardem":
            m = grep(os.path.join(logdir, "stdout.log"), r"memory: max resident ([0-9.]+) MB per rank.*?, ([0-9.]+) MB in all")
            t = grep(os.path.join(logdir, "stdout.log"), r"^time \(s, rank 0 / max over ranks\): (.*)$")
            if m:
                memory.append((n, "pardem", r["ranks"], float(m.group(2))))
            if t:
                breakdown.append((n, r["ranks"], t.group(1)))
        elif r["code"] in ("lammps", "liggghts"):
            for name in ("log.lammps", "log.liggghts", "stdout.log"):
                m = grep(os.path.join(logdir, name), r"Per MPI rank memory allocation \(min/avg/max\) = [0-9.]+ \| ([0-9.]+) \|")
                if m:
                    memory.append((n, r["code"], r["ranks"], float(m.group(1)) * r["ranks"]))
                    break


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="9261,74088,250047")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--codes", default="pardem,lammps,liggghts")
    ap.add_argument("--out", default=os.path.join(ROOT, "tools/bench/results/suite"))
    args = ap.parse_args()
    results = []
    for n in [int(x) for x in args.sizes.split(",")]:
        out = "%s-n%d" % (args.out, n)
        cmd = [os.path.join(ROOT, "tools/bench/peers.py"), "--n", str(n), "--steps", str(STEPS.get(n, 2000)),
               "--repeats", str(args.repeats), "--codes", args.codes, "--out", out]
        for s in PREP.get(n, []):
            cmd += ["--prep-set", s]
        print("+ " + " ".join(cmd), flush=True)
        if subprocess.run(cmd).returncode != 0:
            print("peers.py reported a problem for N = %d (see %s.md)" % (n, out), flush=True)
        results.append((n, json.load(open(out + ".json"))))

    lines = ["# Performance suite", "",
             "%s, `tools/bench/suite.py --repeats %d` (runs by tools/bench/peers.py). Machine: %s." %
             (datetime.datetime.now().isoformat(timespec="minutes"), args.repeats,
              results[0][1].get("machine", {}).get("cpu", "?") if results else "?"), "",
             "Particle-steps per second per core, min / median / max over interleaved repeats; ratio = "
             "pardem-mpi / peer of the medians; efficiency = per-core median on 2 ranks / on 1 rank.", "",
             "| N | code | 1 rank | 2 ranks | efficiency | ratio 1 rank | ratio 2 ranks |",
             "|---:|---|---|---|---:|---:|---:|"]
    memory, breakdown = [], []
    for n, d in results:
        summ = d["summary"]
        med = {}
        for s in summ:
            med[(s["code"], s["ranks"])] = s
        codes = sorted({s["code"] for s in summ}, key=lambda c: ["pardem", "lammps", "lammps-granular", "liggghts"].index(c)
                       if c in ["pardem", "lammps", "lammps-granular", "liggghts"] else 9)
        for c in codes:
            cells = []
            for p in (1, 2):
                s = med.get((c, p))
                cells.append("%.3g / **%.3g** / %.3g" % (s["min"], s["median"], s["max"]) if s and "median" in s else "-")
            s1, s2 = med.get((c, 1)), med.get((c, 2))
            eff = "%.2f" % (s2["median"] / s1["median"]) if s1 and s2 and "median" in s1 and "median" in s2 else "-"
            rat = []
            for p in (1, 2):
                mine, peer = med.get(("pardem", p)), med.get((c, p))
                rat.append("%.2f" % (mine["median"] / peer["median"]) if c != "pardem" and mine and peer and "median" in mine and "median" in peer else "")
            lines.append("| %d | %s | %s | %s | %s | %s | %s |" % (n, c, cells[0], cells[1], eff, rat[0], rat[1]))
        run_logs(n, d, memory, breakdown)
    lines += ["", "Memory (all ranks): pardem-mpi's maximum resident set (includes MPI and libraries); LAMMPS/LIGGGHTS: "
              "their own 'Per MPI rank memory allocation' (data structures only). Bytes per particle from the growth "
              "between the smallest and the largest N (fixed costs cancel):", "",
              "| code | ranks | MB at each N | bytes per particle (growth) |", "|---|---:|---|---:|"]
    for code in ("pardem", "lammps", "liggghts"):
        for p in (1, 2):
            pts = sorted((n, mb) for n, c, r, mb in memory if c == code and r == p)
            if len(pts) >= 2:
                per = (pts[-1][1] - pts[0][1]) * 1e6 / (pts[-1][0] - pts[0][0])
                lines.append("| %s | %d | %s | %.0f |" % (code, p, ", ".join("%.0f (N=%d)" % (mb, n) for n, mb in pts), per))
    lines += ["", "pardem-mpi's time breakdown (first run, rank 0 / slowest rank, seconds):", ""]
    for n, p, t in breakdown:
        lines.append("- N = %d, %d rank(s): %s" % (n, p, t))
    report = "\n".join(lines) + "\n"
    print(report)
    open(args.out + ".md", "w").write(report)
    print("written:", args.out + ".md")


if __name__ == "__main__":
    sys.exit(main())
