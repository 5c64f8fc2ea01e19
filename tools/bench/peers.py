#!/usr/bin/python3
"""Speed of pardem-mpi against peer DEM codes (LAMMPS, LIGGGHTS) on the paper's scene.

One invocation
  1. prepares a relaxed packing once with pardem-mpi (the protocol of jobs/uniaxial.toml up to the
     end of its relax phase; cached under --work and reused unless --fresh),
  2. writes the same starting state for every code (pardem-mpi reads the CSV, LAMMPS/LIGGGHTS a
     data file converted from it) and one input per code for the timed run: S steps of the
     uniaxial cosine compression with the same contact law, damping, time step and neighbor skin,
  3. runs every code on every rank count R times, interleaved (code A, code B, A, B, ...) so that
     the noise of a shared machine hits all codes alike,
  4. prints and writes (Markdown + JSON) particle-steps per second per core, min/median/max over
     the repeats, the ratio pardem-mpi / peer of the medians, and a physics check (box, pressure,
     contacts at the end of the run) that shows every code ran the same scene.

Timings are each code's own step-loop timer: pardem-mpi's "done: N steps in X s wall" and
LAMMPS/LIGGGHTS's "Loop time of X on P procs for S steps". Set-up and file reading are excluded.

How each peer's parameters map to pardem-mpi's (and what cannot be mapped): tools/bench/README.md;
the base job's contact law (linear, Hertz-Mindlin, rolling resistance) in each peer's syntax:
peers_laws.py (a peer that cannot run it is left out with the reason); two-sphere check of the
mapping: peers_law_check.py.
Run with /usr/bin/python3 (Debian's, which has h5py); --help lists the options.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import hashlib
import json
import shutil
import sys
from pathlib import Path

from bench_common import REPO, die, log, mpi_env, short_hash
from peers_codes import ALL_CODES, Code, make_codes, run_all
from peers_inputs import write_lammps_data, write_pardem_job
from peers_report import machine_info, markdown, physics_check, ratios, scene_notes, source_info, summarize
from peers_scene import Scene, load_scene, prepare_packing, read_particles, set_scene_state

DEFAULT_JOB = REPO / "jobs" / "uniaxial.toml"
DEFAULT_BIN = REPO / "build" / "bin" / "pardem-mpi"
DEFAULT_CODES = "pardem,lammps,liggghts"


# ---------------------------------------------------------------------------------------------
# Main

def parse_args(argv=None):
    p = argparse.ArgumentParser(
        description="Particle-steps per second per core of pardem-mpi and peer DEM codes on the "
                    "paper's uniaxial scene (see tools/bench/README.md).")
    p.add_argument("--n", type=int, default=9261, help="particles (default 9261)")
    p.add_argument("--steps", type=int, default=20000, help="timed steps S (default 20000)")
    p.add_argument("--repeats", type=int, default=3, help="repeats R per code and rank count (default 3)")
    p.add_argument("--ranks", default="1,2", help="MPI rank counts, comma separated (default 1,2)")
    p.add_argument("--codes", default=DEFAULT_CODES,
                   help=f"codes, comma separated, from {','.join(ALL_CODES)} (default {DEFAULT_CODES})")
    p.add_argument("--work", type=Path, default=Path("/tmp/bench-work/peers"),
                   help="scratch directory: packing cache, inputs, runs (default /tmp/bench-work/peers)")
    p.add_argument("--fresh", action="store_true", help="prepare the packing again even if cached")
    p.add_argument("--out", type=Path, default=None,
                   help="report path without extension (.md and .json are written); default "
                        "tools/bench/results/peers-<date>")
    p.add_argument("--job", type=Path, default=DEFAULT_JOB, help="base job (default jobs/uniaxial.toml)")
    p.add_argument("--pardem-bin", type=Path, default=DEFAULT_BIN,
                   help="pardem-mpi binary (default build/bin/pardem-mpi; copied into --work first)")
    p.add_argument("--prep-ranks", type=int, default=2, help="ranks of the preparation run (default 2)")
    p.add_argument("--prep-set", action="append", default=[], metavar="KEY=VALUE",
                   help="extra --set for the preparation only, e.g. phase.relax.duration=100 (repeatable)")
    p.add_argument("--mpirun-args", default="", help="extra mpirun arguments, e.g. '--bind-to none'")
    p.add_argument("--timeout", type=float, default=3600, help="seconds per run before it is killed")
    a = p.parse_args(argv)
    a.ranks = [int(x) for x in a.ranks.split(",") if x.strip()]
    a.codes = [x.strip() for x in a.codes.split(",") if x.strip()]
    a.mpirun_args = a.mpirun_args.split()
    a.work = a.work.resolve()
    if a.n < 2 or a.steps < 1 or a.repeats < 1 or not a.ranks or min(a.ranks) < 1:
        p.error("--n >= 2, --steps >= 1, --repeats >= 1 and ranks >= 1 are required")
    return a


def snapshot_binary(src: Path, work: Path) -> Path:
    """A private copy of pardem-mpi, so that a rebuild during the benchmark changes nothing."""
    if not src.exists():
        die(f"{src} does not exist: build it first (tools/build)")
    digest = hashlib.sha256(src.read_bytes()).hexdigest()[:12]
    dst = work / "bin" / f"pardem-mpi-{digest}"
    if not dst.exists():
        dst.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(src, dst)
    return dst


def drop_unavailable(codes: list[Code], notes: list[str]) -> list[Code]:
    """A peer that is not installed is reported, not fatal."""
    kept = []
    for code in codes:
        why = code.available()
        if why:
            notes.append(f"{code.label}: not run: {why}")
            log(f"{code.label}: not run: {why}")
        else:
            kept.append(code)
    return kept


def drop_unsupported(codes: list[Code], scene: Scene, notes: list[str]) -> list[Code]:
    """A peer that cannot run the base job's contact law is reported with the reason, not run."""
    kept = []
    for code in codes:
        why = code.supports(scene)
        if why:
            notes.append(f"{code.name}: not run: {why}")
            log(f"{code.name}: not run: {why}")
        else:
            kept.append(code)
    return kept


def prepare_inputs(args, codes: list[Code], scene: Scene, pardem_bin: Path,
                   env: dict) -> tuple[dict, Path]:
    """Steps 1-4: the packing, the common starting state, every code's input."""
    meta = prepare_packing(scene, args, pardem_bin, env)
    box, rows = read_particles(Path(meta["csv"]))
    if len(rows) != args.n:
        die(f"{meta['csv']} has {len(rows)} particles, not {args.n}")
    set_scene_state(scene, meta, rows, box)
    key = short_hash(meta["csv"], scene.job_text)
    bench_dir = args.work / "scene" / f"n{args.n}-s{args.steps}-{key}"
    bench_dir.mkdir(parents=True, exist_ok=True)
    write_pardem_job(scene, meta, bench_dir, pardem_bin, env, args.timeout)
    write_lammps_data(scene, rows, bench_dir / "data.lmp")
    for code in codes:
        code.setup(scene, bench_dir)
    log(f"scene: N = {scene.n}, S = {scene.steps}, dt = {scene.dt!r}, v0 = {scene.v0:.6f}, "
        f"{scene.lz_path()}; inputs in {bench_dir}")
    return meta, bench_dir


def build_report(args, argv, scene: Scene, meta: dict, bench_dir: Path, codes: list[Code],
                 records: list[dict], machine: dict, pardem_bin: Path, notes: list[str]) -> dict:
    for r in [r for r in records if not r["ok"]]:
        notes.append(f"FAILED: {r['code']} np {r['ranks']} repeat {r['repeat']}: {r['error']} "
                     f"({r['dir']})")
    summary = summarize(records, codes, args.ranks)
    return {
        "command": "tools/bench/peers.py " + " ".join(sys.argv[1:] if argv is None else argv),
        "machine": machine, "source": source_info(pardem_bin),
        "versions": {c.name: c.version() for c in codes},
        "scene": {"n": scene.n, "steps": scene.steps, "dt": scene.dt, "v0": scene.v0,
                  "box": list(scene.box), "axis": scene.axis, "e": scene.e, "period": scene.period,
                  "contact": scene.contact, "damping": scene.damping, "skin": scene.skin,
                  "density": scene.density, "m_eff_mean": scene.m_eff_mean(),
                  "packing": meta, "inputs": str(bench_dir)},
        "repeats": args.repeats, "ranks": args.ranks,
        "summary": summary, "ratios": ratios(summary, codes, args.ranks),
        "physics": physics_check(records, codes, args.ranks),
        "scene_notes": scene_notes(scene, meta, codes), "notes": notes, "runs": records,
    }


def write_report(report: dict, out: Path | None) -> Path:
    out = out or REPO / "tools" / "bench" / "results" / (
        "peers-" + _dt.datetime.now().strftime("%Y-%m-%d-%H%M"))
    out = out.with_suffix("") if out.suffix in (".md", ".json") else out
    out.parent.mkdir(parents=True, exist_ok=True)
    text = markdown(report)
    Path(str(out) + ".md").write_text(text)
    Path(str(out) + ".json").write_text(json.dumps(report, indent=1, default=str) + "\n")
    log("\n" + text)
    log(f"written: {out}.md, {out}.json")
    return out


def main(argv=None) -> int:
    args = parse_args(argv)
    args.work.mkdir(parents=True, exist_ok=True)
    env = mpi_env()
    machine = machine_info()  # before the runs: the load average is the machine's, not ours
    pardem_bin = snapshot_binary(args.pardem_bin.resolve(), args.work)
    notes: list[str] = []
    scene = load_scene(args.job.resolve(), args.n, args.steps)
    codes = drop_unsupported(drop_unavailable(make_codes(args.codes, pardem_bin), notes), scene, notes)
    meta, bench_dir = prepare_inputs(args, codes, scene, pardem_bin, env)
    records = run_all(codes, scene, args, bench_dir, env)
    report = build_report(args, argv, scene, meta, bench_dir, codes, records, machine, pardem_bin,
                          notes)
    write_report(report, args.out)
    return 1 if any(not r["ok"] for r in records) else 0


if __name__ == "__main__":
    sys.exit(main())
