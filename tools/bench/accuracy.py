#!/usr/bin/python3
"""Bulk-level accuracy against run time (docs/accuracy.md, issue "Run time against error").

For each scene (quick: jobs/quick.toml, its full cycle; uniaxial: jobs/uniaxial.toml, loading
tau 0 -> 0.25 only) this script
  1. prepares one packing with pardem-mpi (the scene job's phases before its first deform phase,
     --set output.particle_files=true; cached) and takes its particles-relax.csv,
  2. writes perturbed copies of that CSV: the x coordinate of one particle (the first, middle or
     last row) + amp, absolute, in length units (amp = 1e-12, 1e-9, 1e-6, 1e-4),
  3. writes one derived job per run (start_from the CSV, only the deform phases, the run's
     time.dt_over_tc, time.integrator, neighbors.skin, output.every scaled so that the rows are
     at the same times for every dt) and runs it on --np ranks, one run at a time, after waiting
     until no other pardem-mpi runs and the machine is idle; records the 'done: N steps in X s
     wall' time (minimum over the timed repeats) and the CPU share of the ranks,
  4. compares the curves S_dev(tau), p(tau), F_dev(tau) of every run with the reference run
     (smallest dt) -- a floor run with the same run unperturbed -- at matched tau (linear
     interpolation onto the rows of the run compared with):
       e_S = RMS(S_dev - S_dev_ref) / (max S_dev_ref - min S_dev_ref)   over the window
       e_p = RMS(p / p_ref - 1)
       e_F = RMS(F_dev - F_dev_ref) / (max F_dev_ref - min F_dev_ref)
     with the magnitudes S_dev = sqrt(3 J2)/p and F_dev = sqrt(3 J2(F)) (not the signed
     columns, which jump when the sign of the zz-part flips); window = the loading half-cycle tau
     0 -> 0.5 (quick; the full cycle is reported too) or 0 -> 0.25 (uniaxial),
  5. runs LAMMPS (gran/hooke/history, the input of tools/bench/peers.py) on the quick scene's
     packing at a few dt, a LAMMPS reference and perturbed LAMMPS runs; S_dev and p from its
     pressure tensor (also with its one-step stress lag removed),
  6. writes --out .md and .json, --out-pareto.png (error against wall time, Pareto front, chaos
     floors as bands) and --out-divergence.png (differences along the run); with the default
     --out also docs/figures/accuracy-pareto.png.

Runs are cached in --work (a run is redone only if its job text, its start file or the binary
changes), so the script can be stopped and restarted; --report-only recomputes the tables from
what exists. Give --bin a private copy of pardem-mpi if someone else rebuilds build/.

  tools/bench/accuracy.py --bin /tmp/acc-work/bin/pardem-mpi      # everything (~35 min, 2 cores)
  tools/bench/accuracy.py --scenes quick                          # the quick scene (~20 min)
  tools/bench/accuracy.py --report-only                           # tables and figures again

The parts: accuracy_plan.py (scenes, runs), accuracy_runs.py (pardem-mpi runs), accuracy_lammps.py
(LAMMPS runs), accuracy_curves.py (curves, errors, floors), accuracy_report.py (tables, figures).
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import shutil
import sys
from pathlib import Path

import bench_common
from accuracy_curves import analyse
from accuracy_lammps import LAMMPS_PLAN, lammps_runs
from accuracy_plan import REPO, RESULTS, log, plan_runs, sha
from accuracy_report import divergence_figure, figure, markdown
from accuracy_runs import best_wall, prep_tc_min, prepare, run_pardem


# ---------------------------------------------------------------------------------------------

def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenes", default="quick,uniaxial")
    p.add_argument("--work", type=Path, default=Path("/tmp/acc-work"))
    p.add_argument("--bin", type=Path, default=REPO / "build" / "bin" / "pardem-mpi",
                   help="pardem-mpi (copied into --work/bin first)")
    p.add_argument("--np", type=int, default=2)
    p.add_argument("--ref-n", default="quick=400,uniaxial=200",
                   help="reference dt = tc_min / N per scene")
    p.add_argument("--quick-repeats", type=int, default=3, help="timing repeats of the quick scene's runs")
    p.add_argument("--no-lammps", action="store_true")
    p.add_argument("--only", default="", help="comma-separated run labels to (re)run (default all)")
    p.add_argument("--report-only", action="store_true")
    p.add_argument("--retime", action="store_true",
                   help="time again the cached runs that have no undisturbed timing (cpu share >= --clean-share)")
    p.add_argument("--clean-share", type=float, default=0.9)
    p.add_argument("--idle-cores", type=float, default=0.3,
                   help="before each run, wait until other processes keep fewer cores busy (default 0.3)")
    p.add_argument("--max-wait", type=float, default=900, help="... but at most this many seconds")
    p.add_argument("--out", type=Path, default=RESULTS / "accuracy")
    p.add_argument("--timeout", type=float, default=5400)
    args = p.parse_args(argv)
    args.work = args.work.resolve()
    return args


def private_binary(args) -> Path:
    """The copy of --bin in --work/bin (named by its digest); with --report-only the newest copy."""
    if args.report_only:
        cands = sorted((args.work / "bin").glob("pardem-mpi-*"), key=lambda x: x.stat().st_mtime)
        return cands[-1]
    src = args.bin.resolve()
    binary = args.work / "bin" / f"pardem-mpi-{sha(src.read_bytes())}"
    if not binary.exists():
        binary.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(src, binary)
    return binary


def cached(path: Path, **update) -> dict | None:
    """A run's record as it was written, if it exists (--report-only, or a run left out by --only)."""
    if not path.exists():
        return None
    rec = json.loads(path.read_text())
    rec.update(update)
    return rec


def scene_records(scene: str, args, binary: Path, env: dict, ref_n: int) -> list[dict]:
    """The records of a scene's runs: run (or taken from the cache) now, or read back."""
    meta = prepare(scene, args, binary, env) if not args.report_only else json.loads(
        sorted((args.work / scene).glob("prep-*/meta.json"), key=lambda x: x.stat().st_mtime)[-1].read_text())
    records = []
    only = set(x for x in args.only.split(",") if x)
    for run in plan_runs(scene, ref_n, args.quick_repeats):
        if args.report_only or (only and run["label"] not in only):
            rec = cached(args.work / scene / "runs" / run["label"] / "run.json",
                         **{k: run[k] for k in ("role", "compare_to", "amp", "repeats", "every_scale")})
            if rec is not None:
                best_wall(rec)
                records.append(rec)
            continue
        records.append(run_pardem(scene, run, meta, args, binary, env))
    if scene == "quick" and not args.no_lammps:
        if args.report_only or only:
            for label, N, start, amp, compare_to in LAMMPS_PLAN:
                rec = cached(args.work / "quick" / "lammps" / label / "run.json", amp=amp, compare_to=compare_to)
                records += [rec] if rec is not None else []
        else:
            records += lammps_runs(meta, args, env, prep_tc_min(meta) / 50)
    return records


def write_outputs(rep: dict, out: Path) -> None:
    out.parent.mkdir(parents=True, exist_ok=True)
    Path(str(out) + ".md").write_text(markdown(rep))
    slim = {**rep, "scenes": {k: {kk: vv for kk, vv in v.items() if kk != "divergence"}
                              for k, v in rep["scenes"].items()}}
    Path(str(out) + ".json").write_text(json.dumps(slim, indent=1, default=str) + "\n")
    png = out.parent / (out.name + "-pareto.png")
    figure(rep, png)
    divergence_figure(rep, out.parent / (out.name + "-divergence.png"))
    figs = REPO / "docs" / "figures"
    if figs.is_dir() and out.resolve() == (RESULTS / "accuracy").resolve():
        shutil.copy2(png, figs / "accuracy-pareto.png")
    print(markdown(rep))
    log(f"written: {out}.md, {out}.json, {png}")


def main(argv=None) -> int:
    args = parse_args(argv)
    refn = dict(kv.split("=") for kv in args.ref_n.split(","))
    env = bench_common.mpi_env()
    binary = private_binary(args)
    records = []
    for scene in [s for s in args.scenes.split(",") if s]:
        records += scene_records(scene, args, binary, env, int(refn[scene]))
    import platform
    rep = {"date": _dt.datetime.now().astimezone().isoformat(timespec="seconds"),
           "machine": f"{platform.node()}, nproc {os.cpu_count()}",
           "command": "tools/bench/accuracy.py " + " ".join(sys.argv[1:] if argv is None else argv),
           "binary": binary.name, "binary_sha": sha(binary.read_bytes(), 16), "np": args.np,
           "perturbation": "+amp (absolute, length units) on the x coordinate of one particle",
           "scenes": analyse(records)}
    write_outputs(rep, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
