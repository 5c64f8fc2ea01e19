#!/usr/bin/python3
"""Checkpoint write and read time and bandwidth of pardem-mpi (parallel HDF5, collective).

For N = 9261, 250k, 1M particles (random gas states at v = 0.3: no contacts) and for the paper's
prepared packing (N = 9261 at v0 = 0.66, with its ~32 000 contacts), on 1 and 2 ranks, several
repeats: each run restarts from the state's checkpoint (read time, as pardem-mpi reports it) and
writes a checkpoint after one step (write time). Prints a table and writes it with the raw runs
to --out.md / --out.json.

usage: tools/bench/checkpoint_io.py [--sizes 9261,250000,1000000] [--ranks 1,2] [--repeats 3]
"""
import argparse
import datetime
import json
import os
import re
import shutil
import statistics
import subprocess
import sys

from pardem_tools.mpienv import env  # tools/bench/pardem_tools: a link to tools/pardem_tools

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# The scene of the command-line tests (tests/jobs/short-cycle.toml: particles, contact law, time
# step), with N = {n} and two phases of its own: a gas, and one step to write a checkpoint after.
SCENE = os.path.join(ROOT, "tests", "jobs", "short-cycle.toml")
PHASES = """[[phase]]
name = "gas"
kind = "gas"
volume_fraction = 0.3
duration = 0.0
[[phase]]
name = "step"
kind = "relax"
duration = 0.001
"""


def gas_job(n):
    head = open(SCENE).read().split("[[phase]]")[0]
    for old, new in (("count = 300", "count = %d" % n), ('name = "short-cycle"', 'name = "io"'),
                     ("progress_seconds = 0\n", "progress_seconds = 0\ntimeseries = false\n")):
        assert old in head, old
        head = head.replace(old, new)
    return head + PHASES



def mpirun(np_, args, cwd):
    r = subprocess.run(["mpirun", "-np", str(np_), os.path.join(ROOT, "build/bin/pardem-mpi")] + args,
                       cwd=cwd, capture_output=True, text=True, env=env())
    if r.returncode != 0:
        sys.exit("pardem-mpi failed: %s\n%s" % (" ".join(args), r.stderr[-2000:]))
    return r.stdout


def prepare(work, label, job_text, checkpoint_name):
    d = os.path.join(work, label)
    path = os.path.join(d, "out", checkpoint_name)
    if os.path.exists(path):
        return path
    os.makedirs(d, exist_ok=True)
    open(os.path.join(d, "job.toml"), "w").write(job_text)
    print("preparing", label, "...", flush=True)
    mpirun(2, ["job.toml", "--output", "out"], d)
    return path


def paper_prep_job():
    """jobs/uniaxial.toml up to its relaxation (the prepared packing), then one step."""
    text = open(os.path.join(ROOT, "jobs/uniaxial.toml")).read()
    cut = text.index('[[phase]]\nname = "load"')
    return text[:cut].replace("progress_seconds = 10.0", "progress_seconds = 0.0") + \
        '[[phase]]\nname = "step"\nkind = "relax"\nduration = 0.001\n'


def measure(work, label, checkpoint, job_text, np_, repeat):
    d = os.path.join(work, label, "run-np%d-%d" % (np_, repeat))
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    open(os.path.join(d, "job.toml"), "w").write(job_text)
    out = mpirun(np_, ["job.toml", "--output", "out", "--restart", checkpoint], d)
    read = float(re.search(r"read in ([0-9.e+-]+) s", out).group(1))
    m = re.search(r"checkpoint \S+checkpoint-step\.h5 \(([0-9.]+) MB, ([0-9.e+-]+) s\)", out)
    size = os.path.getsize(os.path.join(d, "out", "checkpoint-step.h5"))
    return {"read_s": read, "write_s": float(m.group(2)), "bytes": size}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="9261,250000,1000000")
    ap.add_argument("--ranks", default="1,2")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--work", default="/tmp/bench-work/checkpoint-io")
    ap.add_argument("--out", default=os.path.join(ROOT, "tools/bench/results/checkpoint-io"))
    args = ap.parse_args()
    os.makedirs(args.work, exist_ok=True)
    cases = []
    for n in [int(x) for x in args.sizes.split(",")]:
        text = gas_job(n)
        cases.append(("gas N=%d" % n, n, prepare(args.work, "gas-%d" % n, text, "checkpoint-gas.h5"), text))
    text = paper_prep_job()
    cases.append(("paper packing N=9261 (contacts)", 9261, prepare(args.work, "paper", text, "checkpoint-relax.h5"), text))
    runs = []
    for label, n, ckpt, text in cases:
        for np_ in [int(x) for x in args.ranks.split(",")]:
            for rep in range(args.repeats):
                r = measure(args.work, label.split()[0] + "-%d" % n if "gas" in label else "paper", ckpt, text, np_, rep)
                r.update(case=label, n=n, ranks=np_)
                runs.append(r)
                print("%-34s ranks %d: write %.3f s, read %.3f s, %.1f MB" % (label, np_, r["write_s"], r["read_s"], r["bytes"] / 1e6), flush=True)
    lines = ["# Checkpoint I/O of pardem-mpi", "",
             "%s on %s, nproc = %d; parallel HDF5 (MPI-IO, collective), `tools/bench/checkpoint_io.py`, %d repeats." %
             (datetime.datetime.now().isoformat(timespec="seconds"), os.uname().nodename, os.cpu_count(), args.repeats), "",
             "| state | ranks | file (MB) | bytes/particle | write s (min / median / max) | write MB/s | read s (min / median / max) | read MB/s |",
             "|---|---:|---:|---:|---|---:|---|---:|"]
    for label, n, _, _ in cases:
        for np_ in [int(x) for x in args.ranks.split(",")]:
            rs = [r for r in runs if r["case"] == label and r["ranks"] == np_]
            w = sorted(r["write_s"] for r in rs)
            rd = sorted(r["read_s"] for r in rs)
            mb = rs[0]["bytes"] / 1e6
            lines.append("| %s | %d | %.1f | %.0f | %.3f / %.3f / %.3f | %.0f | %.3f / %.3f / %.3f | %.0f |" % (
                label, np_, mb, rs[0]["bytes"] / n, w[0], statistics.median(w), w[-1], mb / statistics.median(w),
                rd[0], statistics.median(rd), rd[-1], mb / statistics.median(rd)))
    report = "\n".join(lines) + "\n"
    print(report)
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    open(args.out + ".md", "w").write(report)
    json.dump(runs, open(args.out + ".json", "w"), indent=1)
    print("written:", args.out + ".md", args.out + ".json")


if __name__ == "__main__":
    main()
