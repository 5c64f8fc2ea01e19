#!/usr/bin/python3
"""Issue 32 item 4: the paper's scene at N = 1e7 on this machine (tools/bench/jobs/ten-million.toml).

  ten_million.py restart --run DIR [--ranks 3]      continue DIR's relaxation checkpoint on another
        rank count; compare the final checkpoint bitwise with DIR's; phase times of both runs
  ten_million.py memory --run DIR [--ranks 2,4,8] [--steps 20]
        peak resident memory per rank from DIR's relaxation checkpoint: a branch of STEPS steps with
        an output step and a checkpoint (the peaks a run has) on each rank count (oversubscribed
        above 2: sizes, not times)
  ten_million.py lammps --run DIR [--ranks 2] [--steps 50]
        LAMMPS (pair granular hooke, exact for this law) from the same packing: memory and
        particle-steps per second, beside the pardem-mpi branch of the same steps on as many ranks
  ten_million.py report                             tools/bench/results/ten-million.md from the json

DIR is the output folder of `mpirun -np 2 pardem-mpi tools/bench/jobs/ten-million.toml --output DIR`
(its log: DIR.log). Each command adds its part to tools/bench/results/ten-million.json.
"""
import argparse
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

from bench_common import machine
from pardem_tools.mpienv import env  # tools/bench/pardem_tools: a link to tools/pardem_tools

ROOT = Path(__file__).resolve().parents[2]
JOB = ROOT / "tools" / "bench" / "jobs" / "ten-million.toml"
RESULTS = ROOT / "tools" / "bench" / "results"
JSON = RESULTS / "ten-million.json"


def log(msg):
    print(f"ten_million: {msg}", flush=True)


def run(cmd, logfile, cwd=None):
    """Runs cmd under /usr/bin/time -v; returns (exit status, wall seconds, its output)."""
    t0 = time.time()
    with open(logfile, "w") as f:
        rc = subprocess.call(["/usr/bin/time", "-v"] + cmd, stdout=f, stderr=subprocess.STDOUT, cwd=cwd, env=env())
    return rc, time.time() - t0, Path(logfile).read_text(errors="replace")


def save(part, value):
    data = json.loads(JSON.read_text()) if JSON.exists() else {}
    data[part] = value
    data["machine"] = machine()
    JSON.write_text(json.dumps(data, indent=1))
    log(f"{part} -> {JSON}")


def memory_lines(text):
    """pardem-mpi's 'memory:' report: largest rank's peak, the total, bytes per particle by structure."""
    m = re.search(r"memory: max resident ([\d.]+) MB per rank \(largest\), ([\d.]+) MB in all", text)
    s = re.search(r"memory by structure at the end, bytes per particle \(all ranks\): (\d+) = (.*)", text)
    out = {"max_rss_rank_mb": float(m.group(1)), "rss_all_mb": float(m.group(2))} if m else {}
    if s:
        out["structures_bytes_per_particle"] = int(s.group(1))
        out["by_structure"] = {k.strip(): int(v) for k, v in re.findall(r"([a-z ]+) (\d+)", s.group(2))}
    return out


def phase_times(text):
    """Wall seconds of each phase from the progress lines' clock: the run prints 'phase NAME: ...'
    at each end with its elapsed time; checkpoints with their size and write time."""
    phases = [{"phase": p, "steps": int(n), "seconds": float(t)}
              for p, n, t in re.findall(r"phase (\S+) done: (\d+) steps in ([\d.]+) s wall", text)]
    cks = [{"file": Path(f).name, "mb": float(mb), "seconds": float(s)}
           for f, mb, s in re.findall(r"checkpoint (\S+) \(([\d.]+) MB, ([\d.]+) s\)", text)]
    reads = [float(x) for x in re.findall(r"(?:restart|start) from \S+: \d+ particles, .*, read in ([\d.]+) s", text)]
    return {"phases": phases, "checkpoints": cks, "reads": reads}


def phases_by_mtime(run_dir):
    """A run without 'phase ... done' lines (an older binary): each phase's wall time from its
    end-of-phase checkpoint's time stamp (DIR.start holds the start, written by the launcher)."""
    start = Path(f"{run_dir}.start")
    if not start.exists():
        return []
    import datetime as dt
    t = dt.datetime.fromisoformat(start.read_text().strip().replace("Z", "+00:00")).timestamp()
    out = []
    for name in ("gas", "compress", "relax", "load"):
        ck = Path(run_dir) / f"checkpoint-{name}.h5"
        if ck.exists():
            out.append({"phase": name, "seconds": round(ck.stat().st_mtime - t, 1), "from": "checkpoint time stamps"})
            t = ck.stat().st_mtime
    return out


def binary(args):
    return str(Path(args.binary).resolve())


def cmd_restart(args):
    src = Path(args.run)
    ck = src / "checkpoint-relax.h5"
    out = Path(f"{src}-r{args.ranks}")
    rc, wall, text = run(["mpirun", "-np", str(args.ranks), binary(args), str(JOB), "--output", str(out),
                          "--restart", str(ck), "--overwrite"], f"{out}.log")
    if rc != 0:
        sys.exit(f"the restart failed (exit {rc}), see {out}.log")
    a, b = Path(f"{out}-cmp/a"), Path(f"{out}-cmp/b")
    for d in (a, b):
        d.mkdir(parents=True, exist_ok=True)
    for d, s in ((a, src), (b, out)):
        link = d / "checkpoint-load.h5"
        if link.exists() or link.is_symlink():
            link.unlink()
        link.symlink_to((s / "checkpoint-load.h5").resolve())
    cmp = subprocess.run([sys.executable, str(ROOT / "tools" / "compare-outputs"), str(a), str(b)],
                         capture_output=True, text=True)
    first = Path(f"{src}.log").read_text(errors="replace") if Path(f"{src}.log").exists() else ""
    first_run = phase_times(first) | memory_lines(first)
    if not first_run["phases"]:
        first_run["phases"] = phases_by_mtime(src)
    save("restart", {"ranks_from": 2, "ranks_to": args.ranks, "identical": cmp.returncode == 0,
                     "compare": cmp.stdout.strip().splitlines()[-1:] + cmp.stderr.strip().splitlines()[-3:],
                     "restart_wall_s": round(wall, 1), "restart": phase_times(text) | memory_lines(text),
                     "first_run": first_run})
    log(cmp.stdout.strip().splitlines()[-1] if cmp.stdout.strip() else cmp.stderr)


def branch_job(args, work, steps, out_every):
    """A job that starts from the relaxation checkpoint and relaxes `steps` steps (dt of the run)."""
    text = JOB.read_text()
    head = text[:text.index("[[phase]]")]
    start = f'[particles]\nstart_from = "{Path(args.run).resolve()}/checkpoint-relax.h5"\ndensity = 2000.0\n\n'
    head = re.sub(r"\[particles\].*?\n\n", start, head, flags=re.S)
    head = re.sub(r"every = \d+", f"every = {out_every}", head)
    dt = 0.00920157  # (the run's dt, printed at its start; duration = steps dt rounds to steps)
    job = work / "branch.toml"
    job.write_text(head + f'[[phase]]\nname = "branch"\nkind = "relax"\nduration = {steps * dt:.8f}\n')
    return job


def cmd_memory(args):
    work = Path(f"{args.run}-mem")
    work.mkdir(exist_ok=True)
    job = branch_job(args, work, args.steps, max(1, args.steps // 2))
    rows = []
    for p in [int(x) for x in args.ranks.split(",")]:
        rc, wall, text = run(["mpirun", "-np", str(p), binary(args), str(job), "--output", str(work / f"np{p}"),
                              "--overwrite"], work / f"np{p}.log")
        if rc != 0:
            sys.exit(f"np {p} failed (exit {rc}), see {work}/np{p}.log")
        rows.append({"ranks": p, "wall_s": round(wall, 1), **memory_lines(text), **phase_times(text),
                     "time_v_max_rss_mb": time_v_rss(text)})
        log(f"np {p}: {rows[-1].get('max_rss_rank_mb')} MB per rank (largest), wall {wall:.0f} s")
    save("memory", {"steps": args.steps, "rows": rows})


def time_v_rss(text):
    m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", text)
    return round(int(m.group(1)) / 1024, 1) if m else None


def write_data(ck, path, density):
    """The checkpoint's particles as a LAMMPS data file (atom_style sphere), streamed in chunks."""
    import h5py
    import numpy as np
    with h5py.File(ck, "r") as f, open(path, "w") as out:
        box = f["state"].attrs["box"]
        n = f["particles/radius"].shape[0]
        out.write(f"pardem-mpi checkpoint {ck} (ten_million.py)\n\n{n} atoms\n1 atom types\n\n")
        for a, L in zip("xyz", box):
            out.write(f"0 {L!r} {a}lo {a}hi\n")
        out.write("\nAtoms # sphere\n\n")
        step = 1_000_000
        for k in range(0, n, step):
            ids = f["particles/id"][k:k + step].astype(np.int64) + 1
            r = f["particles/radius"][k:k + step]
            x = f["particles/position"][k:k + step].astype(np.float64) * (box / 2.0 ** 64)
            cols = np.column_stack([ids, np.ones_like(ids), 2 * r, np.full_like(r, density), x])
            np.savetxt(out, cols, fmt=["%d", "%d", "%.17g", "%.17g", "%.17g", "%.17g", "%.17g"])
        out.write("\nVelocities\n\n")
        for k in range(0, n, step):
            ids = f["particles/id"][k:k + step].astype(np.int64) + 1
            v, w = f["particles/velocity"][k:k + step], f["particles/angular_velocity"][k:k + step]
            np.savetxt(out, np.column_stack([ids, v, w]), fmt=["%d"] + ["%.17g"] * 6)
    return n


def lammps_input(steps, dt, skin):
    # The job's law: kn 1e5, kt 2e4, gamma_n 100, gamma_t 20 (absolute: 'damping velocity' and
    # x_gamma_t = gamma_t / gamma_n), mu 0.1; background damping 100 (fix viscous, translation only:
    # LAMMPS has no rotational one).
    return "\n".join([
        "units lj", "dimension 3", "boundary p p p", "newton off", "atom_style sphere", "atom_modify map array",
        "comm_modify vel yes", "read_data data.lmp", "pair_style granular",
        "pair_coeff * * hooke 100000.0 100.0 tangential linear_history 20000.0 0.2 0.1 damping velocity",
        f"neighbor {skin} bin", "neigh_modify delay 0 every 1 check yes", "fix integrate all nve/sphere",
        "fix damp all viscous 100.0", "compute pv all pressure thermo_temp virial",
        "thermo_style custom step elapsed c_pv ke atoms", f"thermo {steps}", f"timestep {dt!r}",
        f"run {steps}", ""])


def pardem_loop(text):
    """The step loop's seconds (pair, neighbors, halo, integrate: max over ranks) and steps of a
    pardem-mpi log, without the checkpoint I/O and the analysis that LAMMPS's loop time leaves out."""
    t = dict(re.findall(r"(\w+) [\d.]+/([\d.]+)", text.split("time (s, rank 0 / max over ranks):")[1].splitlines()[0]))
    steps = int(re.search(r"done: (\d+) steps", text).group(1))
    return {k: float(t[k]) for k in ("pair", "neighbors", "halo", "integrate", "analysis", "io")}, steps


def cmd_lammps(args):
    work = Path(f"{args.run}-lammps")
    work.mkdir(exist_ok=True)
    data = work / "data.lmp"
    if not data.exists():
        t0 = time.time()
        n = write_data(Path(args.run) / "checkpoint-relax.h5", data, 2000.0)
        log(f"data.lmp: {n} atoms in {time.time() - t0:.0f} s")
    (work / "in.bench").write_text(lammps_input(args.steps, 0.00920157, 0.2))
    if args.reuse and (work / "lammps.out").exists():
        rc, wall, text = 0, 0.0, (work / "lammps.out").read_text(errors="replace")
    else:
        rc, wall, text = run(["mpirun", "-np", str(args.ranks), "lmp", "-in", "in.bench", "-log", "lammps.log"],
                             work / "lammps.out", cwd=work)
    if rc != 0:
        sys.exit(f"LAMMPS failed (exit {rc}), see {work}/lammps.out")
    text_lammps = text
    loop = re.search(r"Loop time of ([\d.]+) on (\d+) procs for (\d+) steps with (\d+) atoms", text)
    mem = re.search(r"Per MPI rank memory allocation \(min/avg/max\) = ([\d.]+) \| ([\d.]+) \| ([\d.]+) Mbytes", text)
    n, steps, secs = int(loop.group(4)), int(loop.group(3)), float(loop.group(1))
    lam = {"loop_s": secs, "steps": steps, "atoms": n, "particle_steps_per_s": n * steps / secs,
           "per_rank_mb_min_avg_max": [float(x) for x in mem.groups()] if mem else None,
           "max_rss_rank_mb": time_v_rss(text), "wall_s": round(wall, 1)}
    job = branch_job(args, work, args.steps, args.steps)
    if args.reuse and (work / "pardem.log").exists():
        wall, text = 0.0, (work / "pardem.log").read_text(errors="replace")
    else:
        rc, wall, text = run(["mpirun", "-np", str(args.ranks), binary(args), str(job), "--output",
                              str(work / "pardem"), "--overwrite"], work / "pardem.log")
    sections, steps = pardem_loop(text)
    loop = sum(sections[k] for k in ("pair", "neighbors", "halo", "integrate"))
    par = {"wall_s": round(wall, 1), **memory_lines(text), "max_rss_rank_mb_time_v": time_v_rss(text),
           "sections_s": sections, "steps": steps, "loop_s": loop, "particle_steps_per_s": n * steps / loop,
           "rebuilds": int(re.search(r"(\d+) rebuilds", text).group(1))}
    lam["neighbor_builds"] = int(re.search(r"Neighbor list builds = (\d+)", text_lammps).group(1))
    save("lammps", {"ranks": int(args.ranks), "steps": args.steps, "lammps": lam, "pardem": par})
    log(f"LAMMPS {lam['particle_steps_per_s']:.3g} particle-steps/s, pardem-mpi {par.get('particle_steps_per_s')}")


def phase_table(run):
    rows = ["| phase | steps | wall (s) |", "|---|---:|---:|"]
    rows += [f"| {p['phase']} | {p.get('steps', '')} | {p['seconds']:.1f} |" for p in run.get("phases", [])]
    rows += [f"| checkpoint {c['file']} | {c['mb']:.0f} MB | {c['seconds']:.1f} |" for c in run.get("checkpoints", [])]
    rows += [f"| checkpoint read | | {r:.1f} |" for r in run.get("reads", [])]
    return rows


def mem_text(m):
    if not m:
        return "(not reported)"
    parts = ", ".join(f"{k} {v}" for k, v in m.get("by_structure", {}).items())
    return (f"max resident {m.get('max_rss_rank_mb')} MB per rank (largest), {m.get('rss_all_mb')} MB in all; "
            f"structures at the end {m.get('structures_bytes_per_particle')} bytes per particle ({parts})")


def cmd_report(_args):
    d = json.loads(JSON.read_text())
    m = d.get("machine", "")
    out = ["# N = 1e7 on one 2-core machine (issue 32)", "",
           f"Machine: {m}. Written by "
           "`tools/bench/ten_million.py report` from tools/bench/results/ten-million.json; the commands are in "
           "the script's usage.", ""]
    r = d.get("restart")
    if r:
        out += ["## The run and its restart", "",
                f"First run (2 ranks): {mem_text(r['first_run'])}.", ""] + phase_table(r["first_run"]) + [""]
        out += [f"Restart from the relaxation's checkpoint on {r['ranks_to']} ranks ({r['restart_wall_s']} s wall): "
                f"final checkpoint {'IDENTICAL' if r['identical'] else 'DIFFERENT'} to the first run's "
                f"({'; '.join(r['compare'])}). {mem_text(r['restart'])}.", ""] + phase_table(r["restart"]) + [""]
    mem = d.get("memory")
    if mem:
        out += ["## Peak resident memory per rank against the rank count", "",
                f"A branch of {mem['steps']} relaxation steps from the relaxation checkpoint, with an output step "
                "and a phase-end checkpoint (oversubscribed above 2 ranks: sizes, not times).", "",
                "| ranks | max resident per rank (MB, largest) | x ranks (MB) | in all (MB) | bytes per particle "
                "(resident, all) | structures at the end (bytes per particle) |", "|---:|---:|---:|---:|---:|---:|"]
        for row in mem["rows"]:
            rss = row.get("max_rss_rank_mb", 0)
            out.append(f"| {row['ranks']} | {rss:.0f} | {rss * row['ranks']:.0f} | {row.get('rss_all_mb', 0):.0f} | "
                       f"{row.get('rss_all_mb', 0) * 1e6 / 1e7:.0f} | {row.get('structures_bytes_per_particle')} |")
        out.append("")
    lam = d.get("lammps")
    if lam:
        a, b, p = lam["lammps"], lam["pardem"], int(lam["ranks"])
        sec = b["sections_s"]
        out += ["## LAMMPS from the same packing", "",
                f"The relaxed packing, {lam['steps']} steps of relaxation on {p} ranks, one run each (N = 1e7 is too "
                "large to repeat here: no min/median/max). Loop time: LAMMPS's 'Loop time'; pardem-mpi's pair + "
                "neighbors + halo + integrate (max over ranks), without its checkpoint I/O and analysis.", "",
                "| code | steps | loop (s) | s per step | particle-steps/s (per rank) | neighbor builds | "
                "memory per rank |", "|---|---:|---:|---:|---:|---:|---|",
                f"| LAMMPS (pair granular hooke) | {a['steps']} | {a['loop_s']:.1f} | {a['loop_s'] / a['steps']:.2f} | "
                f"{a['particle_steps_per_s']:.3g} ({a['particle_steps_per_s'] / p:.3g}) | {a.get('neighbor_builds')} | "
                f"max resident {a['max_rss_rank_mb']:.0f} MB; own accounting {a['per_rank_mb_min_avg_max'][2]:.0f} MB |",
                f"| pardem-mpi | {b['steps']} | {b['loop_s']:.1f} | {b['loop_s'] / b['steps']:.2f} | "
                f"{b['particle_steps_per_s']:.3g} ({b['particle_steps_per_s'] / p:.3g}) | {b['rebuilds']} | max resident "
                f"{b.get('max_rss_rank_mb'):.0f} MB (largest rank; {mem_text(b)}) |", "",
                f"pardem-mpi's sections (s, max over ranks): pair {sec['pair']:.1f}, neighbors {sec['neighbors']:.1f}, "
                f"halo {sec['halo']:.1f}, integrate {sec['integrate']:.1f}, analysis {sec['analysis']:.1f}, "
                f"io {sec['io']:.1f}. Ratio of the particle-steps per second, pardem-mpi / LAMMPS: "
                f"{b['particle_steps_per_s'] / a['particle_steps_per_s']:.2f}.", ""]
    (RESULTS / "ten-million.md").write_text("\n".join(out) + "\n")
    print("\n".join(out))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("command", choices=["restart", "memory", "lammps", "report"])
    ap.add_argument("--run", default="/work/big/tm2")
    ap.add_argument("--ranks", default=None)
    ap.add_argument("--steps", type=int, default=None)
    ap.add_argument("--binary", default=str(ROOT / "build" / "bin" / "pardem-mpi"))
    ap.add_argument("--reuse", action="store_true", help="lammps: parse the logs of the last runs, do not run")
    args = ap.parse_args()
    defaults = {"restart": ("3", 0), "memory": ("2,4,8", 20), "lammps": ("2", 50), "report": ("", 0)}
    args.ranks = args.ranks or defaults[args.command][0]
    args.steps = args.steps or defaults[args.command][1]
    {"restart": cmd_restart, "memory": cmd_memory, "lammps": cmd_lammps, "report": cmd_report}[args.command](args)


if __name__ == "__main__":
    main()
