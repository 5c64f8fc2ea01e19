#!/usr/bin/python3
"""What "skip what a scene doesn't need" buys: pardem-mpi's compiled force-loop variants against
the general kernel (job key contact.kernel = "general", same trajectory, tested), and analysis
only on output steps against analysis on every step. The paper's packing (N = 9261, from
tools/bench/peers.py's cache), S steps of uniaxial loading, 1 rank, interleaved repeats;
prints and writes min / median / max particle-steps per second and the gain of each variant.

usage: tools/bench/variants.py [--steps 5000] [--repeats 5] [--ranks 1]
"""
import argparse
import glob
import json
import os
import re
import statistics
import subprocess

from pardem_tools.mpienv import env  # tools/bench/pardem_tools: a link to tools/pardem_tools

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

CASES = [  # (label, --set overrides), in pairs: the variant, then the general kernel
    ("mu = 0.1 (friction + damping: the general kernel)", []),
    ("mu = 0: frictionless variant", ["contact.mu=0.0"]),
    ("mu = 0: general kernel", ["contact.mu=0.0", "contact.kernel=\"general\""]),
    ("mu = 0.1, no contact damping: undamped variant", ["contact.gamma_n=0.0", "contact.gamma_t=0.0"]),
    ("mu = 0.1, no contact damping: general kernel", ["contact.gamma_n=0.0", "contact.gamma_t=0.0", "contact.kernel=\"general\""]),
    ("mu = 0.1, analysis every step", ["output.every=1"]),
]



def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=5000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--ranks", type=int, default=1)
    ap.add_argument("--out", default=os.path.join(ROOT, "tools/bench/results/variants"))
    args = ap.parse_args()
    csv = sorted(glob.glob("/tmp/bench-work/peers/prep/n9261-*/out/particles-relax.csv"))
    if not csv:
        raise SystemExit("no packing: run tools/bench/peers.py once (it prepares and caches it)")
    work = "/tmp/bench-work/variants"
    os.makedirs(work, exist_ok=True)
    text = open(os.path.join(ROOT, "jobs/uniaxial.toml")).read()
    head = text[: text.index("[[phase]]")].replace("progress_seconds = 10.0", "progress_seconds = 0.0")
    head = re.sub(r"(?ms)^\[particles\].*?(?=^\[contact\])", '[particles]\nstart_from = "%s"\ndensity = 2000.0\n\n' % csv[0], head)
    head = head.replace("every = 500", "every = 1000")
    open(os.path.join(work, "job.toml"), "w").write(head + (
        '[[phase]]\nname = "bench"\nkind = "deform"\ndirection = [0.0, 0.0, 1.0]\nvolume_fraction_max = 0.82\n'
        'period = 2500.0\ntau_end = %.10f\n' % (args.steps * 0.0092025057017632 / 2500.0)))
    rates = {label: [] for label, _ in CASES}
    for rep in range(args.repeats):
        for label, sets in CASES:
            cmd = ["mpirun", "-np", str(args.ranks), os.path.join(ROOT, "build/bin/pardem-mpi"), "job.toml", "--output", "out"]
            for s in sets:
                cmd += ["--set", s]
            out = subprocess.run(cmd, cwd=work, capture_output=True, text=True, env=env()).stdout
            m = re.search(r"done: (\d+) steps in ([0-9.]+) s wall, ([0-9.e+]+) particle-steps/s \(([0-9.e+]+) per rank\)", out)
            rates[label].append(float(m.group(4)))
            print("%-52s %.3e per rank" % (label, rates[label][-1]), flush=True)
    med = {k: statistics.median(v) for k, v in rates.items()}
    lines = ["# Kernel variants of pardem-mpi", "",
             "`tools/bench/variants.py --steps %d --repeats %d --ranks %d`: N = 9261 (the paper's packing), %d steps of "
             "uniaxial loading, interleaved repeats; particle-steps per second per rank." % (args.steps, args.repeats, args.ranks, args.steps), "",
             "| case | min | median | max |", "|---|---:|---:|---:|"]
    for label, _ in CASES:
        v = sorted(rates[label])
        lines.append("| %s | %.3e | %.3e | %.3e |" % (label, v[0], med[label], v[-1]))
    gain = lambda a, b: med[a] / med[b]
    lines += ["", "Gains (ratio of medians):", "",
              "- frictionless variant vs general kernel at mu = 0: **%.2fx**" % gain(CASES[1][0], CASES[2][0]),
              "- undamped variant vs general kernel without contact damping: **%.2fx**" % gain(CASES[3][0], CASES[4][0]),
              "- analysis only on output steps (every 1000) vs on every step: **%.2fx**" % gain(CASES[0][0], CASES[5][0])]
    report = "\n".join(lines) + "\n"
    print(report)
    open(args.out + ".md", "w").write(report)
    json.dump(rates, open(args.out + ".json", "w"), indent=1)


if __name__ == "__main__":
    main()
