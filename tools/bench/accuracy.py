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
"""
from __future__ import annotations

import argparse
import datetime as _dt
import hashlib
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import peers  # noqa: E402  (helpers: TOML writing, MPI environment, runs, LAMMPS inputs)

REPO = Path(__file__).resolve().parents[2]
RESULTS = REPO / "tools" / "bench" / "results"

# Scenes: base job, the window of the error metric, the derived phases, output rows per tc_min.
SCENES = {
    "quick": {
        "job": "jobs/quick.toml", "window": (0.0, 0.5), "window_full": (0.0, 1.0),
        "window_early": (0.0, 0.03),   # before the first contact events decorrelate the runs
        "tau_end": None,           # the job's full cycle (load + unload)
        "every_per_N": 4,          # output.every = 4 N steps: every 4 tc_min (= 200 steps at tc/50)
    },
    "uniaxial": {
        "job": "jobs/uniaxial.toml", "window": (0.0, 0.25), "window_full": None,
        "window_early": (0.0, 0.03),
        "tau_end": 0.25,           # loading to tau = 0.25 only, the unload phase dropped
        "every_per_N": 10,         # = 500 steps at tc/50, the job's output.every
    },
}


def log(msg: str) -> None:
    print(f"[{_dt.datetime.now().strftime('%H:%M:%S')}] {msg}", flush=True)


def sha(data: bytes | str, n: int = 12) -> str:
    if isinstance(data, str):
        data = data.encode()
    return hashlib.sha256(data).hexdigest()[:n]


# ---------------------------------------------------------------------------------------------
# The plan: which runs

def plan_runs(scene: str, ref_N: int, quick_repeats: int) -> list[dict]:
    """One dict per run: label, N (dt = tc_min / N), integrator, skin, start ('base' or the index
    of the perturbed particle, with amp = the perturbation), role (ref, sweep, skin, cadence,
    floor), compare_to (the run it is measured against; default the reference), every_scale
    (output cadence relative to the default) and timing repeats."""
    R = []
    ref = f"ref-N{ref_N}"

    def add(label, N, integ="predictor", skin=0.1, start="base", role="sweep", every_scale=1.0,
            repeats=1, amp=None, compare_to=None):
        R.append(dict(label=label, N=N, integrator=integ, skin=skin, start=start, role=role,
                      every_scale=every_scale, repeats=repeats, compare_to=compare_to or ref,
                      amp=amp if start != "base" else None))

    def floor(label, N, k, amp, integ="predictor"):
        add(label, N, integ=integ, start=k, amp=amp, role="floor",
            compare_to=ref if N == ref_N else f"{integ}-N{N}")

    # timing repeats: only the short runs of the quick scene (the trajectory is the same bits)
    def rep(N):
        return quick_repeats if (scene == "quick" and N <= 50) else 1

    add(ref, ref_N, role="ref")
    for N in (10, 20, 50, 100, 200):
        if N < ref_N:
            add(f"predictor-N{N}", N, repeats=rep(N))
    for N in (10, 20, 50, 100, 200):
        if N < ref_N and (scene == "quick" or N <= 50):
            add(f"half-step-N{N}", N, integ="half-step", repeats=rep(N))
    for sk in (0.05, 0.2, 0.4):
        add(f"skin{sk:g}-N50", 50, skin=sk, role="skin", repeats=rep(50))
    # chaos floors: the same run from a perturbed packing, against the unperturbed one
    floor("predictor-N50-pert1", 50, 1, 1e-12)
    floor("predictor-N50-a1e-06-p1", 50, 1, 1e-6)
    floor("predictor-N50-a1e-06-p2", 50, 2, 1e-6)
    if scene == "quick":
        floor("predictor-N50-pert2", 50, 2, 1e-12)
        floor("predictor-N50-a1e-09-p1", 50, 1, 1e-9)
        floor("predictor-N50-a0.0001-p1", 50, 1, 1e-4)
        floor("half-step-N50-pert1", 50, 1, 1e-12, integ="half-step")
        floor("half-step-N50-a1e-06-p1", 50, 1, 1e-6, integ="half-step")
        add("cadence0.1-N50", 50, every_scale=0.1, role="cadence", repeats=rep(50))
        add("cadence10-N50", 50, every_scale=10.0, role="cadence", repeats=rep(50))
        floor(f"{ref}-pert1", ref_N, 1, 1e-12)
        floor(f"{ref}-pert2", ref_N, 2, 1e-12)
        floor(f"{ref}-pert3", ref_N, 3, 1e-12)
        floor(f"{ref}-a1e-06-p1", ref_N, 1, 1e-6)
        floor("predictor-N50-a1e-06-p3", 50, 3, 1e-6)
    else:  # the long references last: the cheap runs first, so that a stopped sweep has them
        R = R[1:] + R[:1]
        floor(f"{ref}-pert1", ref_N, 1, 1e-12)
    return R


# ---------------------------------------------------------------------------------------------
# Machine: wait for other heavy runs

def foreign_pardem() -> list[str]:
    """pardem-mpi processes on the machine that are not ours (we run one at a time and wait for
    it, so any process left is someone else's)."""
    out = subprocess.run(["pgrep", "-af", "pardem-mpi"], capture_output=True, text=True).stdout
    me = os.getpid()
    lines = []
    for ln in out.splitlines():
        pid = int(ln.split()[0])
        if pid == me or "accuracy.py" in ln or "pgrep" in ln:
            continue
        lines.append(ln)
    return lines


def wait_for_machine(poll: float = 20.0) -> float:
    t0 = time.time()
    said = False
    while True:
        others = foreign_pardem()
        if not others:
            return time.time() - t0
        if not said:
            log("waiting for other pardem-mpi runs to end: " + "; ".join(o[:100] for o in others))
            said = True
        time.sleep(poll)


# ---------------------------------------------------------------------------------------------
# Packing, perturbed starts, derived jobs

def prepare(scene: str, args, binary: Path, env: dict) -> dict:
    cfg = SCENES[scene]
    job_path = REPO / cfg["job"]
    sc = peers.load_scene(job_path, 0, 1)
    n = int(sc.job["particles"]["count"])
    text = peers.prep_job_text(sc)
    sets = ["output.particle_files=true", "output.progress_seconds=0"]
    key = sha(text + "\n".join(sets) + binary.name)
    pdir = args.work / scene / f"prep-{key}"
    meta_path = pdir / "meta.json"
    if meta_path.exists():
        meta = json.loads(meta_path.read_text())
        log(f"{scene}: packing {meta['csv']} (cached)")
        return meta
    if pdir.exists():
        shutil.rmtree(pdir)
    pdir.mkdir(parents=True)
    (pdir / "prep.toml").write_text(text)
    cmd = ["mpirun", "-np", str(args.np), str(binary), "prep.toml", "--output", "out"]
    for s in sets:
        cmd += ["--set", s]
    waited = wait_for_machine()
    log(f"{scene}: preparing the packing (N = {n}): {' '.join(cmd)}")
    rc, out = peers.run(cmd, pdir, pdir / "prep.log", env, args.timeout)
    last = tomllib.loads(text)["phase"][-1]["name"]
    csv = pdir / "out" / f"particles-{last}.csv"
    if rc != 0 or not csv.exists():
        sys.exit(f"accuracy.py: the preparation failed (exit {rc}), see {pdir / 'prep.log'}")
    done = re.search(r"^done: (\d+) steps in ([0-9.]+) s wall", out, re.M)
    relax = [ln for ln in out.splitlines() if re.match(r"phase \S+: (relaxed|reached)", ln)]
    meta = {"csv": str(csv), "n": n, "job": cfg["job"], "command": " ".join(cmd),
            "cwd": str(pdir), "wall_s": float(done.group(2)) if done else None,
            "relax": relax[-1] if relax else "", "waited_s": round(waited, 1),
            "date": _dt.datetime.now().isoformat(timespec="seconds")}
    meta_path.write_text(json.dumps(meta, indent=1))
    log(f"{scene}: packing done ({meta['wall_s']} s wall); {meta['relax']}")
    return meta


def prep_tc_min(meta: dict) -> float:
    """tc_min of the packing's particles (the 'tc_min' attribute of the preparation's time series)."""
    import h5py
    with h5py.File(Path(meta["csv"]).parent / "timeseries.h5", "r") as f:
        return float(f.attrs["tc_min"])


def perturbed_csv(meta: dict, k: int, amp: float) -> Path:
    """A copy of the packing with the x coordinate of one particle changed by +amp (absolute, in
    length units; k = 1: the first row, 2: the middle row, 3: the last row of the file)."""
    src = Path(meta["csv"])
    dst = src.with_name(f"particles-relax-pert{k}.csv" if amp == 1e-12 else
                        f"particles-relax-pert{k}-a{amp:g}.csv")
    if dst.exists():
        return dst
    lines = src.read_text().splitlines(keepends=True)
    rows = [i for i, ln in enumerate(lines) if ln.strip() and not ln.startswith("#")][1:]  # after header
    i = rows[{1: 0, 2: len(rows) // 2, 3: len(rows) - 1}[k]]
    cols = lines[i].rstrip("\n").split(",")
    x = float(cols[2])
    xn = x + amp
    if float(repr(xn)) == x:
        sys.exit(f"accuracy.py: the perturbation of {x!r} by {amp:g} is not representable")
    cols[2] = repr(xn)
    lines[i] = ",".join(cols) + "\n"
    dst.write_text("".join(lines))
    (dst.with_suffix(".txt")).write_text(
        f"particle id {cols[0]}: x {x!r} -> {xn!r} (+{amp:g} absolute, {amp / x:.2e} relative)\n")
    return dst


def derived_job(scene: str, run: dict, csv: Path, run_dir: Path) -> str:
    cfg = SCENES[scene]
    base = tomllib.loads((REPO / cfg["job"]).read_text())
    phases = []
    for p in base["phase"]:
        if p.get("kind") != "deform":
            continue
        p = dict(p)
        if cfg["tau_end"] is not None:
            if p.get("tau_begin", 0.0) >= cfg["tau_end"]:
                continue  # the unload phase
            p["tau_end"] = min(p["tau_end"], cfg["tau_end"])
        phases.append(p)
    every = max(1, int(round(cfg["every_per_N"] * run["N"] * run["every_scale"])))
    parts = [
        f"# Written by tools/bench/accuracy.py ({scene}, run {run['label']}); base job {cfg['job']}.\n",
        peers.toml_table("job", {"name": f"acc-{scene}-{run['label']}"}),
        peers.toml_table("particles", {"density": float(base["particles"]["density"]),
                                       "start_from": os.path.relpath(csv, run_dir)}),
        peers.toml_table("contact", base["contact"]),
        peers.toml_table("damping", base.get("damping", {})),
        peers.toml_table("time", {"dt_over_tc": 1.0 / run["N"], "integrator": run["integrator"]}),
        peers.toml_table("neighbors", {"skin": float(run["skin"])}),
        peers.toml_table("output", {"every": every, "progress_seconds": 0.0}),
        peers.toml_table("checkpoint", {"at_phase_end": False}),
    ]
    for p in phases:
        p.pop("output_every", None)
        parts.append(peers.toml_table("phase", p, array=True))
    return "\n".join(parts)


# ---------------------------------------------------------------------------------------------
# Running pardem-mpi

def cpu_busy(seconds: float = 3.0) -> float:
    """Cores kept busy by the whole machine over `seconds` (from /proc/stat)."""
    def snap():
        w = [int(x) for x in open("/proc/stat").readline().split()[1:]]
        idle = w[3] + w[4]
        return sum(w), idle
    t0, i0 = snap()
    time.sleep(seconds)
    t1, i1 = snap()
    return (os.cpu_count() or 1) * (1.0 - (i1 - i0) / max(1, t1 - t0))


def wait_idle(args) -> tuple[float, float]:
    """Waits until no other pardem-mpi runs and the machine is idle (other processes keep less
    than --idle-cores busy), at most --max-wait seconds; returns (seconds waited, busy cores seen)."""
    t0 = time.time()
    waited = wait_for_machine()
    said = False
    while True:
        busy = cpu_busy()
        if busy < args.idle_cores or time.time() - t0 > args.max_wait:
            return waited + (time.time() - t0), busy
        if not said:
            log(f"waiting for the machine to be idle ({busy:.2f} cores busy)")
            said = True
        time.sleep(10)


def timed(cmd: list[str], cwd: Path, logfile: Path, env: dict, args, ranks: int) -> tuple:
    """Runs cmd after waiting for an idle machine; returns (exit status, output text, record of
    the conditions). cpu_share = CPU time of the ranks / (elapsed x ranks): below ~0.9 the run was
    descheduled by another load and its wall time is too long."""
    waited, busy = wait_idle(args)
    import resource
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.time()
    rc, out = peers.run(cmd, cwd, logfile, env, args.timeout)
    el = time.time() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    cond = {"waited_s": round(waited, 1), "busy_before": round(busy, 2),
            "loadavg": round(os.getloadavg()[0], 2), "elapsed_s": round(el, 2),
            "cpu_share": round(cpu / (el * ranks), 3) if el > 0 else None}
    return rc, out, cond


def best_wall(rec: dict) -> None:
    """The run's wall time: the minimum over its timed repeats (the least disturbed one)."""
    rec["wall_s"] = min(rec["walls"])
    rec["cpu_share_best"] = max([(c.get("cpu_share") or 0) for c in rec.get("conditions", [])] or [None], key=lambda x: x or 0)


def run_pardem(scene: str, run: dict, meta: dict, args, binary: Path, env: dict) -> dict:
    csv = Path(meta["csv"]) if run["start"] == "base" else perturbed_csv(meta, run["start"], run["amp"])
    rdir = args.work / scene / "runs" / run["label"]
    rdir.mkdir(parents=True, exist_ok=True)
    text = derived_job(scene, run, csv, rdir)
    key = sha(text + binary.name + sha(csv.read_bytes()))
    rec_path = rdir / "run.json"
    rec = None
    if rec_path.exists():
        rec = json.loads(rec_path.read_text())
        if rec.get("key") != key or not rec.get("ok"):
            rec = None
    if rec is not None:
        rec.update({k: run[k] for k in ("role", "compare_to", "amp", "repeats", "every_scale")})
        rec.setdefault("conditions", [])
        clean_share = [c for c in rec["conditions"] if (c.get("cpu_share") or 0) >= args.clean_share]
        todo = run["repeats"] - len(rec["walls"])
        if args.retime and len(clean_share) == 0 and run["role"] in ("sweep", "skin", "cadence"):
            todo = max(todo, 1)
        if todo <= 0:
            best_wall(rec)
            return rec
        first = False
    else:
        (rdir / "job.toml").write_text(text)
        rec = {"scene": scene, **run, "key": key, "csv": str(csv), "walls": [], "ok": False,
               "dir": str(rdir), "conditions": []}
        todo = run["repeats"]
        first = True
    for r in range(todo):
        n = len(rec["walls"])
        out_dir = "out" if (first and r == 0) else f"out-r{n + 1}"
        cmd = ["mpirun", "-np", str(args.np), str(binary), "job.toml", "--output", out_dir]
        log(f"{scene} {run['label']} (timed run {n + 1}): {' '.join(cmd)}")
        rc, out, cond = timed(cmd, rdir, rdir / f"stdout-r{n + 1}.log", env, args, args.np)
        m = re.search(r"^done: (\d+) steps in ([0-9.]+) s wall.*?(\d+) rebuilds", out, re.M)
        if rc != 0 or not m:
            rec["error"] = f"exit {rc}; " + peers.tail(out, 4)
            rec["ok"] = False
            log(f"  FAILED: {rec['error']}")
            rec_path.write_text(json.dumps(rec, indent=1))
            return rec
        rec["steps"] = int(m.group(1))
        rec["rebuilds"] = int(m.group(3))
        rec["walls"].append(float(m.group(2)))
        cond["wall_s"] = float(m.group(2))
        rec["conditions"].append(cond)
        rec["command"] = " ".join(cmd[:-2]) + f"   (in {rdir})"
        if out_dir != "out":  # repeats are for the timing; the trajectory must be the same bits
            same = identical_series(rdir / "out" / "timeseries.h5", rdir / out_dir / "timeseries.h5")
            rec.setdefault("repeat_identical", []).append(same)
            shutil.rmtree(rdir / out_dir, ignore_errors=True)
        log(f"  {rec['steps']} steps in {rec['walls'][-1]:.2f} s wall, {rec['rebuilds']} rebuilds, "
            f"cpu share {cond['cpu_share']}, {cond['busy_before']} cores busy before")
    rec["ok"] = True
    best_wall(rec)
    rec_path.write_text(json.dumps(rec, indent=1))
    return rec


def identical_series(a: Path, b: Path) -> bool:
    import h5py
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        return all(np.array_equal(fa[k][:], fb[k][:], equal_nan=True)
                   for k in ("s_dev_signed", "pressure", "f_dev_signed", "step"))


# ---------------------------------------------------------------------------------------------
# LAMMPS on the quick scene's packing

# label, N (dt = tc_min / N), start, perturbation, compared with
LAMMPS_PLAN = [("lammps-ref-N400", 400, "base", None, None),
               ("lammps-ref-N400-pert1", 400, 1, 1e-12, "lammps-ref-N400")]
LAMMPS_PLAN += [(f"lammps-N{N}", N, "base", None, "lammps-ref-N400") for N in (10, 20, 50, 100)]
LAMMPS_PLAN += [("lammps-N50-pert1", 50, 1, 1e-12, "lammps-N50"),
                ("lammps-N50-a1e-06-p1", 50, 1, 1e-6, "lammps-N50"),
                ("lammps-N50-a1e-06-p2", 50, 2, 1e-6, "lammps-N50")]


def lammps_runs(meta: dict, args, env: dict, dt_tc50: float) -> list[dict]:
    """gran/hooke/history (tools/bench/peers.py's input, mass-scaled damping, half-step
    velocities, no rotational background damping) over the quick scene's full cycle."""
    if not shutil.which("lmp"):
        log("LAMMPS: 'lmp' not found, skipped")
        return []
    sc = peers.load_scene(REPO / SCENES["quick"]["job"], 0, 1)
    box, rows = peers.read_particles(Path(meta["csv"]))
    sc.n = len(rows)
    peers.set_scene_state(sc, {"csv": meta["csv"]}, rows, box)
    tc_min = dt_tc50 * 50.0
    T = sc.period
    out = []
    for label, N, start, amp, compare_to in LAMMPS_PLAN:
        rdir = args.work / "quick" / "lammps" / label
        rdir.mkdir(parents=True, exist_ok=True)
        csv = Path(meta["csv"]) if start == "base" else perturbed_csv(meta, start, amp)
        b2, rows2 = peers.read_particles(csv)
        sc.csv = csv
        peers.write_lammps_data(sc, rows2, rdir / "data.lmp")
        sc.dt = tc_min / N
        steps = int(round(T / sc.dt))
        every = 4 * N
        text = lammps_cycle_input(sc, steps, every)
        key = sha(text + sha((rdir / "data.lmp").read_bytes()))
        rec_path = rdir / "run.json"
        if rec_path.exists():
            rec = json.loads(rec_path.read_text())
            if rec.get("key") == key and rec.get("ok"):
                rec.update(amp=amp, compare_to=compare_to)
                out.append(rec)
                continue
        (rdir / "in.lammps").write_text(text)
        cmd = ["mpirun", "-np", str(args.np), "lmp", "-in", "in.lammps", "-log", "log.lammps",
               "-nocite", "-screen", "none"]
        log(f"quick {label}: {' '.join(cmd)}")
        rc, text_out, cond = timed(cmd, rdir, rdir / "stdout.log", env, args, args.np)
        body = (rdir / "log.lammps").read_text(errors="replace") if (rdir / "log.lammps").exists() else ""
        m = re.search(r"^Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps", body, re.M)
        rec = {"scene": "quick", "code": "lammps", "label": label, "N": N, "start": start,
               "amp": amp, "compare_to": compare_to,
               "role": "ref" if label == "lammps-ref-N400" else ("floor" if start != "base" else "sweep"),
               "integrator": "LAMMPS (half-step)", "skin": sc.skin, "key": key, "dir": str(rdir),
               "ok": rc == 0 and bool(m), "conditions": [cond],
               "command": " ".join(cmd) + f"   (in {rdir})", "dt": sc.dt}
        if rec["ok"]:
            rec["wall_s"] = float(m.group(1))
            rec["walls"] = [rec["wall_s"]]
            rec["cpu_share_best"] = cond["cpu_share"]
            rec["steps"] = int(m.group(3))
            nb = re.search(r"^Neighbor list builds = (\d+)", body, re.M)
            rec["rebuilds"] = int(nb.group(1)) if nb else None
            log(f"  {rec['steps']} steps in {rec['wall_s']:.2f} s (loop time), cpu share {cond['cpu_share']}")
        else:
            rec["error"] = f"exit {rc}; " + peers.tail(body or text_out, 4)
            log(f"  FAILED: {rec['error']}")
        rec_path.write_text(json.dumps(rec, indent=1))
        out.append(rec)
    return out


def lammps_cycle_input(sc, steps: int, every: int) -> str:
    ax = "xyz"[sc.axis]
    gbt = float(sc.damping.get("translational", 0.0))
    L = [f"# Written by tools/bench/accuracy.py: LAMMPS on the quick scene's packing, {steps} steps of",
         f"# {sc.lz_path()} (tau 0 -> 1), remapped affinely, velocities peculiar.",
         "units lj", "dimension 3", "boundary p p p", "newton off", "atom_style sphere",
         "atom_modify map array", "comm_modify vel yes", "read_data data.lmp", "",
         f"variable dt equal {sc.dt!r}", f"variable T equal {sc.period!r}",
         f"variable L0 equal {sc.box[sc.axis]!r}", f"variable e equal {sc.e!r}",
         "variable t equal elapsed*v_dt",
         "variable dL equal -v_L0*v_e*(1-cos(2*PI*v_t/v_T))/2",
         "variable rL equal -v_L0*v_e*PI/v_T*sin(2*PI*v_t/v_T)",
         "variable tau equal v_t/v_T", ""]
    L += peers.pair_lines(sc, "lammps")
    L += ["", f"neighbor {sc.skin!r} bin", "neigh_modify delay 0 every 1 check yes",
          "fix integrate all nve/sphere", f"fix damp all viscous {gbt!r}",
          f"fix strain all deform 1 {ax} variable v_dL v_rL remap x", "",
          "# full pressure tensor (kinetic + virial), as pardem-mpi's stress",
          "compute pt all pressure thermo_temp",
          "thermo_style custom step v_tau l" + ax + " c_pt[1] c_pt[2] c_pt[3] c_pt[4] c_pt[5] c_pt[6]",
          "thermo_modify norm no format float %.15g",
          f"thermo {every}", f"timestep {sc.dt!r}", f"run {steps}", ""]
    return "\n".join(L)


# ---------------------------------------------------------------------------------------------
# Curves and errors

def load_curves(rec: dict) -> dict | None:
    """tau, S_dev, p, F_dev of a run. S_dev and F_dev are the magnitudes sqrt(3 J2) (/ p): the
    signed columns jump by 2 |F_dev| when F_zz - (F_xx + F_yy)/2 changes sign while F_xx != F_yy,
    which happens in the loading half and would dominate any difference metric."""
    if not rec.get("ok"):
        return None
    if rec.get("code") == "lammps":
        return lammps_curves(Path(rec["dir"]) / "log.lammps")
    import h5py
    with h5py.File(Path(rec["dir"]) / "out" / "timeseries.h5", "r") as f:
        tau = f["tau"][:]
        tau[f["step"][:] == 0] = 0.0  # the initial row (before the phase: tau NaN) is tau = 0
        d = {"tau": tau, "s": f["s_dev"][:], "p": f["pressure"][:], "f": f["f_dev"][:],
             "t": f["t"][:]}
        d["dt"] = float(f.attrs["dt"])
        d["tc_min"] = float(f.attrs["tc_min"])
    return clean(d)


def clean(d: dict) -> dict:
    keep = ~np.isnan(d["tau"])
    tau = d["tau"][keep]
    _, idx = np.unique(tau, return_index=True)
    for k in ("tau", "s", "p", "f", "t"):
        if k in d and d[k] is not None:
            d[k] = d[k][keep][idx]
    return d


def lammps_curves(logf: Path) -> dict:
    header, rows = None, []
    for line in logf.read_text(errors="replace").splitlines():
        w = line.split()
        if w and w[0] == "Step":
            header = w
        elif header and len(w) == len(header) and w[0].isdigit():
            rows.append([float(x) for x in w])
        elif line.startswith("Loop time"):
            header = None
    a = np.array(rows)
    tau = a[:, 1]
    pxx, pyy, pzz, pxy, pxz, pyz = a[:, 3:9].T
    p = (pxx + pyy + pzz) / 3.0
    sdev = np.sqrt(0.5 * ((pxx - pyy) ** 2 + (pyy - pzz) ** 2 + (pzz - pxx) ** 2)
                   + 3.0 * (pxy ** 2 + pxz ** 2 + pyz ** 2))
    return clean({"tau": tau, "s": sdev / p, "p": p, "f": None, "t": None})


def matched(run: dict, ref: dict, window: tuple):
    lo, hi = window
    hi = min(hi, run["tau"].max(), ref["tau"].max())
    m = (ref["tau"] >= lo - 1e-12) & (ref["tau"] <= hi + 1e-12)
    return ref["tau"][m], m


def errors(run: dict, ref: dict, window: tuple) -> dict:
    """e_S, e_p, e_F of run against ref over the window (docs/accuracy.md), and the maxima."""
    g, m = matched(run, ref, window)
    out = {"rows": int(m.sum())}
    for q in ("s", "p", "f"):
        if run.get(q) is None or ref.get(q) is None:
            continue
        y = np.interp(g, run["tau"], run[q])
        r = ref[q][m]
        if q == "p":
            dev = y / r - 1.0
            out["p"] = float(np.sqrt(np.mean(dev ** 2)))
            out["p_max"] = float(np.max(np.abs(dev)))
        else:
            rng = float(r.max() - r.min())
            out[q] = float(np.sqrt(np.mean((y - r) ** 2)) / rng)
            out[q + "_max"] = float(np.max(np.abs(y - r)) / rng)
            out[q + "_range"] = rng
    return out


def divergence(run: dict, ref: dict) -> dict:
    """|S_dev - S_dev_ref| and |p/p_ref - 1| along the whole run (for the divergence figure)."""
    g, m = matched(run, ref, (0.0, 1.0))
    out = {"tau": g.tolist()}
    for q in ("s", "p"):
        if run.get(q) is None:
            continue
        y = np.interp(g, run["tau"], run[q])
        out[q] = (np.abs(y / ref[q][m] - 1.0) if q == "p" else np.abs(y - ref[q][m])).tolist()
    return out


# ---------------------------------------------------------------------------------------------
# Report

def fmt(x, spec=".2e"):
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, spec)


def deform_period(scene: str) -> float:
    job = tomllib.loads((REPO / SCENES[scene]["job"]).read_text())
    return float(next(p for p in job["phase"] if p.get("kind") == "deform")["period"])


def floor_name(r: dict) -> str:
    return f"{r['code']} {r['integrator']} tc_min/{r['N']}, +{r['amp']:g}"


def analyse(records: list[dict]) -> dict:
    """Errors of every run against the run it is compared with (the reference, or for the floor
    runs the same run unperturbed), per scene; the chaos floors grouped by code, integrator, dt
    and perturbation (min - max over the perturbed particles)."""
    out = {}
    by_scene = {}
    for r in records:
        by_scene.setdefault(r["scene"], []).append(r)
    for scene, recs in by_scene.items():
        cfg = SCENES[scene]
        curves = {r["label"]: load_curves(r) for r in recs}
        labels = {r["label"] for r in recs}
        pref = next((r for r in recs if r["role"] == "ref" and r.get("code") != "lammps"), None)
        res, div = [], {}
        for r in recs:
            code = "lammps" if r.get("code") == "lammps" else "pardem"
            row = {k: r.get(k) for k in ("label", "N", "integrator", "skin", "role", "start", "amp",
                                         "compare_to", "wall_s", "walls", "steps", "rebuilds",
                                         "every_scale", "cpu_share_best", "conditions",
                                         "repeat_identical", "command", "dt")}
            row["code"] = code
            c = curves.get(r["label"])
            base = r.get("compare_to")
            if r["role"] == "ref":
                base = None
            if c is not None and base in labels and curves.get(base) is not None:
                row["err"] = errors(c, curves[base], cfg["window"])
                if cfg["window_full"]:
                    row["err_full"] = errors(c, curves[base], cfg["window_full"])
                row["err_early"] = errors(c, curves[base], cfg["window_early"])
                div[r["label"]] = divergence(c, curves[base])
            if code == "lammps" and "err" in row:
                # LAMMPS's thermo output at step n has the virial of the forces computed before
                # fix deform moved the box at the end of step n: the stress lags its box (and
                # tau) by one step. The same comparison with tau - dt/T for both runs:
                T = deform_period(scene)
                br = next(x for x in recs if x["label"] == base)
                c2 = dict(c, tau=c["tau"] - r["dt"] / T)
                b2 = dict(curves[base], tau=curves[base]["tau"] - br["dt"] / T)
                row["err_lagfix"] = errors(c2, b2, cfg["window"])
            if r["role"] in ("skin", "cadence") and "predictor-N50" in labels:  # against skin 0.1
                row["err_vs_N50"] = errors(c, curves["predictor-N50"], cfg["window"])
                if cfg["window_full"]:
                    row["err_vs_N50_full"] = errors(c, curves["predictor-N50"], cfg["window_full"])
                div[r["label"] + " vs predictor-N50"] = divergence(c, curves["predictor-N50"])
            res.append(row)
        floors = {}
        for x in res:
            if x["role"] == "floor" and "err" in x:
                f = floors.setdefault(floor_name(x), {"code": x["code"], "integrator": x["integrator"],
                                                      "N": x["N"], "amp": x["amp"], "runs": []})
                f["runs"].append(x["label"])
                for q in ("s", "p", "f"):
                    if q in x["err"]:
                        lo, hi = f.get(q, [math.inf, -math.inf])
                        f[q] = [min(lo, x["err"][q]), max(hi, x["err"][q])]
                    if q in x.get("err_early", {}):
                        lo, hi = f.get(q + "_early", [math.inf, -math.inf])
                        f[q + "_early"] = [min(lo, x["err_early"][q]), max(hi, x["err_early"][q])]
                    if "err_full" in x and q in x["err_full"]:
                        lo, hi = f.get(q + "_full", [math.inf, -math.inf])
                        f[q + "_full"] = [min(lo, x["err_full"][q]), max(hi, x["err_full"][q])]
        lref = next((r for r in recs if r["role"] == "ref" and r.get("code") == "lammps"), None)
        md = None
        if lref and pref and curves.get(lref["label"]) is not None and curves.get(pref["label"]) is not None:
            md = errors(curves[lref["label"]], curves[pref["label"]], cfg["window"])
        c0 = curves.get(pref["label"]) if pref else None
        out[scene] = {"runs": res, "floors": floors, "lammps_vs_pardem_ref": md,
                      "dt_tc50": c0["tc_min"] / 50 if c0 else None,
                      "tc_min": c0["tc_min"] if c0 else None, "window": cfg["window"],
                      "window_full": cfg["window_full"], "window_early": cfg["window_early"], "reference": pref["label"] if pref else None,
                      "divergence": div}
    return out


def band(s: dict, code: str, integ: str, N, amp: float, q: str):
    for f in s["floors"].values():
        if f["code"] == code and f["integrator"] == integ and f["amp"] == amp and (N is None or f["N"] == N) and q in f:
            return f[q]
    return None


def markdown(rep: dict) -> str:
    L = ["# Bulk accuracy against run time (tools/bench/accuracy.py)", "",
         f"{rep['date']}, {rep['machine']}; command `{rep['command']}`; pardem-mpi binary "
         f"{rep['binary']} (sha256 {rep['binary_sha']}), {rep['np']} MPI ranks.", "",
         "Metric (docs/accuracy.md): at the rows of the run compared with (matched tau, linear "
         "interpolation), e_S = RMS(S_dev - S_dev_ref) / range(S_dev_ref), e_p = RMS(p/p_ref - 1), "
         "e_F = RMS(F_dev - F_dev_ref) / range(F_dev_ref), over the window (S_dev, F_dev: the "
         "magnitudes sqrt(3 J2)). Runs are compared with the reference (smallest dt); a floor run "
         "(one x coordinate of the packing + amp, absolute) with the same run unperturbed. Wall: "
         "the run's 'done: ... s wall' (minimum over the timed repeats) or LAMMPS's 'Loop time'; "
         "cpu share = CPU time of the ranks / (elapsed x ranks) of the best repeat (below ~0.9: "
         "another load took cores, or a short run dominated by start-up).", ""]
    for scene, s in rep["scenes"].items():
        cfg = SCENES[scene]
        w = s["window"]
        we = s["window_early"]
        L += [f"## Scene {scene} ({cfg['job']}, window tau {w[0]:g} -> {w[1]:g}, early window "
              f"tau {we[0]:g} -> {we[1]:g}; reference {s['reference']})", ""]
        if s["tc_min"]:
            L += [f"tc_min = {s['tc_min']:.6g}; dt = tc_min/50 = {s['dt_tc50']:.6g}.", ""]
        full = s["window_full"] is not None
        L += ["### Chaos floors (min - max over the perturbed particles)", "",
              "| floor: code, integrator, dt, perturbation | runs | e_S | e_p | e_F | e_S early |" +
              (" e_S full cycle | e_p full cycle | e_F full cycle |" if full else ""),
              "|---|---:|---:|---:|---:|---:|" + ("---:|---:|---:|" if full else "")]
        for k, f in sorted(s["floors"].items(), key=lambda kv: (kv[1]["code"], kv[1]["integrator"], kv[1]["N"], kv[1]["amp"])):
            def rng(q):
                return f"{fmt(f[q][0])} - {fmt(f[q][1])}" if q in f else "-"
            L.append(f"| {k} | {len(f['runs'])} | {rng('s')} | {rng('p')} | {rng('f')} | {rng('s_early')} |" +
                     (f" {rng('s_full')} | {rng('p_full')} | {rng('f_full')} |" if full else ""))
        L += ["", "### Runs", "",
              "| code | run | integrator | dt | skin | rows every | steps | rebuilds | wall (s) | cpu share | "
              "e_S | e_p | e_F | max abs S | max rel p | e_S early | e_p early |" + (" e_S full | e_p full | e_F full |" if full else ""),
              "|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|" + ("---:|---:|---:|" if full else "")]
        order = {"ref": 0, "sweep": 1, "skin": 2, "cadence": 3, "floor": 4}
        for r in sorted(s["runs"], key=lambda x: (x["code"], order.get(x["role"], 9), x["integrator"], -(x["N"] or 0), x["label"])):
            e = r.get("err", {})
            every = f"{r['every_scale'] * SCENES[scene]['every_per_N']:g} tc_min" if r.get("every_scale") else "4 tc_min"
            cells = [r["code"], r["label"], r["integrator"], f"tc_min/{r['N']}", f"{r['skin']:g}", every,
                     r.get("steps", "-"), r.get("rebuilds", "-"), fmt(r.get("wall_s"), ".2f"),
                     fmt(r.get("cpu_share_best"), ".2f"),
                     fmt(e.get("s")), fmt(e.get("p")), fmt(e.get("f")), fmt(e.get("s_max")), fmt(e.get("p_max")),
                     fmt(r.get("err_early", {}).get("s")), fmt(r.get("err_early", {}).get("p"))]
            if full:
                ef = r.get("err_full", {})
                cells += [fmt(ef.get("s")), fmt(ef.get("p")), fmt(ef.get("f"))]
            L.append("| " + " | ".join(str(c) for c in cells) + " |")
        sk = [r for r in s["runs"] if "err_vs_N50" in r]
        if sk:
            L += ["", "Skin and output cadence against the same run with skin 0.1 and the default "
                  "cadence (predictor, tc_min/50):", "",
                  "| run | skin | rebuilds | wall (s) | e_S | e_p | e_F |" + (" e_S full | e_F full |" if full else ""),
                  "|---|---:|---:|---:|---:|---:|---:|" + ("---:|---:|" if full else "")]
            for r in sorted(sk, key=lambda x: (x["role"], x["skin"], x.get("every_scale", 1))):
                e = r["err_vs_N50"]
                ef = r.get("err_vs_N50_full", {})
                L.append(f"| {r['label']} | {r['skin']:g} | {r.get('rebuilds')} | {fmt(r.get('wall_s'), '.2f')} | "
                         f"{fmt(e.get('s'))} | {fmt(e.get('p'))} | {fmt(e.get('f'))} |" +
                         (f" {fmt(ef.get('s'))} | {fmt(ef.get('f'))} |" if full else ""))
        lm = [r for r in s["runs"] if "err_lagfix" in r]
        if lm:
            L += ["", "LAMMPS with its stress taken one step earlier in tau (its thermo virial lags the box "
                  "by one step, see docs/accuracy.md):", "",
                  "| run | dt | wall (s) | e_S as printed | e_S lag-corrected | e_p as printed | e_p lag-corrected |",
                  "|---|---|---:|---:|---:|---:|---:|"]
            for r in sorted(lm, key=lambda x: (x["role"], -x["N"], x["label"])):
                e, f = r["err"], r["err_lagfix"]
                L.append(f"| {r['label']} | tc_min/{r['N']} | {fmt(r.get('wall_s'), '.2f')} | {fmt(e.get('s'))} | "
                         f"{fmt(f.get('s'))} | {fmt(e.get('p'))} | {fmt(f.get('p'))} |")
        if s.get("lammps_vs_pardem_ref"):
            m = s["lammps_vs_pardem_ref"]
            L += ["", f"LAMMPS reference against pardem-mpi's reference (a model difference: mass-scaled "
                      f"damping, no rotational background damping, not an error): e_S = {fmt(m.get('s'))}, "
                      f"e_p = {fmt(m.get('p'))}."]
        L.append("")
    return "\n".join(L) + "\n"


def pareto(points):
    """Non-dominated (wall, err) points, sorted by wall."""
    front, best = [], float("inf")
    for w, e in sorted(points):
        if e < best:
            front.append((w, e))
            best = e
    return front


def figure(rep: dict, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import LogLocator, ScalarFormatter
    scenes = list(rep["scenes"])
    qs = [("err", "s", "S_dev: RMS / range"), ("err", "p", "p: RMS relative"),
          ("err", "f", "F_dev: RMS / range"), ("err_early", "s", "S_dev (early window): RMS / range")]
    fig, axes = plt.subplots(len(scenes), len(qs), figsize=(21, 5.0 * len(scenes)), squeeze=False)
    style = {("pardem", "predictor"): ("o-", "C0", "pardem-mpi predictor"),
             ("pardem", "half-step"): ("s--", "C1", "pardem-mpi half-step"),
             ("lammps", "LAMMPS (half-step)"): ("^:", "C3", "LAMMPS gran/hooke/history (vs LAMMPS ref.)")}
    for i, scene in enumerate(scenes):
        s = rep["scenes"][scene]
        for j, (ek, q, title) in enumerate(qs):
            fq = q if ek == "err" else q + "_early"  # the floors' key
            ax = axes[i][j]
            pts = []
            for key, (mk, col, lab) in style.items():
                rs = sorted([r for r in s["runs"] if r["code"] == key[0] and r["integrator"] == key[1]
                             and r["role"] == "sweep" and q in r.get(ek, {})], key=lambda r: r["wall_s"])
                if not rs:
                    continue
                ax.plot([r["wall_s"] for r in rs], [r[ek][q] for r in rs], mk, color=col, label=lab, ms=6)
                for r in rs:
                    ax.annotate(f"/{r['N']}", (r["wall_s"], r[ek][q]), textcoords="offset points",
                                xytext=(4, 4), fontsize=7, color=col)
                if key[0] == "pardem":
                    pts += [(r["wall_s"], r[ek][q]) for r in rs]
            lm = sorted([r for r in s["runs"] if ek == "err" and r["role"] == "sweep" and q in r.get("err_lagfix", {})],
                        key=lambda r: r["wall_s"])
            if lm:
                ax.plot([r["wall_s"] for r in lm], [r["err_lagfix"][q] for r in lm], "^:", color="C3",
                        mfc="none", ms=6, label="LAMMPS, stress lag of one step removed")
            sk = [r for r in s["runs"] if r["role"] == "skin" and q in r.get(ek, {})]
            if sk:
                ax.plot([r["wall_s"] for r in sk], [r[ek][q] for r in sk], "D", color="C2", ms=5,
                        label="pardem-mpi skin 0.05 / 0.2 / 0.4 (predictor, tc/50)")
                for r in sk:
                    ax.annotate(f"skin {r['skin']:g}", (r["wall_s"], r[ek][q]), textcoords="offset points",
                                xytext=(4, -10), fontsize=7, color="C2")
                pts += [(r["wall_s"], r[ek][q]) for r in sk]
            if pts:
                fr = pareto(pts)
                ax.step([w for w, _ in fr] + [max(w for w, _ in pts) * 1.3], [e for _, e in fr] + [fr[-1][1]],
                        where="post", color="k", lw=1.0, alpha=0.6, label="Pareto front (pardem-mpi)")
            sat = band(s, "pardem", "predictor", 50, 1e-6, fq)
            if sat:
                ax.axhspan(sat[0] / 1.1, sat[1] * 1.1, color="0.55", alpha=0.35,
                           label=f"chaos floor: +1e-6 on one x, tc/50 ({sat[0]:.1e} - {sat[1]:.1e})")
            lin = band(s, "pardem", "predictor", max(r["N"] for r in s["runs"]), 1e-12, fq)
            if lin:
                ax.axhspan(lin[0] / 1.1, lin[1] * 1.1, color="C4", alpha=0.25,
                           label=f"floor of +1e-12 at the reference dt ({lin[0]:.1e} - {lin[1]:.1e})")
            lsat = band(s, "lammps", "LAMMPS (half-step)", 50, 1e-6, fq)
            if lsat:
                ax.axhline(lsat[1], color="C3", ls="-.", lw=0.9, label=f"LAMMPS chaos floor (+1e-6, tc/50: {lsat[1]:.1e})")
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.xaxis.set_major_formatter(ScalarFormatter())
            ax.xaxis.set_minor_locator(LogLocator(subs=(2, 5)))
            ax.xaxis.set_minor_formatter(ScalarFormatter())
            ax.tick_params(axis="x", which="minor", labelsize=7)
            ax.set_xlabel("wall time of the run (s, 2 ranks)")
            ax.set_ylabel(f"error of {title}")
            w = s["window"] if ek == "err" else s["window_early"]
            ax.set_title(f"{scene} ({SCENES[scene]['job']}), tau {w[0]:g} -> {w[1]:g}: {title.split(':')[0]}", fontsize=9)
            ax.grid(True, which="both", alpha=0.25)
            if j == 0:
                ax.legend(fontsize=7, loc="best")
    fig.suptitle("Error of the bulk curves against a small-dt reference (quick: tc_min/400, paper scene: tc_min/200) vs run time; "
                 "labels: dt = tc_min / N", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def divergence_figure(rep: dict, path: Path) -> None:
    """How differences grow along the run: |S_dev - S_dev_ref|(tau) and |p/p_ref - 1|(tau)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    scenes = list(rep["scenes"])
    fig, axes = plt.subplots(len(scenes), 2, figsize=(14, 4.6 * len(scenes)), squeeze=False)
    for i, scene in enumerate(scenes):
        s = rep["scenes"][scene]
        d = s["divergence"]
        ref = s["reference"]
        curves = [(f"predictor-N{N}", f"dt = tc/{N} vs the reference", plt.cm.viridis(k / 4.5), "-")
                  for k, N in enumerate((10, 20, 50, 100, 200))]
        curves += [(f"{ref}-pert1", "+1e-12 vs unperturbed, both at the reference dt", "C3", "-"),
                   (f"{ref}-a1e-06-p1", "+1e-6 vs unperturbed, both at the reference dt", "C1", "-"),
                   ("predictor-N50-a1e-06-p1", "+1e-6 vs unperturbed, both tc/50", "C1", "--"),
                   ("predictor-N50-a0.0001-p1", "+1e-4 vs unperturbed, both tc/50", "C5", "--"),
                   ("skin0.4-N50 vs predictor-N50", "skin 0.4 vs 0.1, both tc/50", "0.4", ":")]
        for j, (q, lab) in enumerate((("s", "|S_dev - S_dev,ref|"), ("p", "|p / p_ref - 1|"))):
            ax = axes[i][j]
            for key, name, col, ls in curves:
                if key in d and q in d[key]:
                    y = np.maximum(np.array(d[key][q]), 1e-17)
                    ax.semilogy(d[key]["tau"], y, ls, color=col, lw=1.0, label=name)
            ax.set_xlabel("tau")
            ax.set_ylabel(lab)
            ax.set_title(f"{scene}: {lab} along the run", fontsize=9)
            ax.grid(True, which="both", alpha=0.25)
            if j == 0:
                ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ---------------------------------------------------------------------------------------------

def main(argv=None) -> int:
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
    refn = dict(kv.split("=") for kv in args.ref_n.split(","))
    scenes = [s for s in args.scenes.split(",") if s]
    env = peers.mpi_env()
    binary = args.work / "bin" / "pardem-mpi"
    if not args.report_only:
        src = args.bin.resolve()
        digest = sha(src.read_bytes())
        binary = args.work / "bin" / f"pardem-mpi-{digest}"
        if not binary.exists():
            binary.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, binary)
    else:
        cands = sorted((args.work / "bin").glob("pardem-mpi-*"), key=lambda x: x.stat().st_mtime)
        binary = cands[-1]
    records = []
    for scene in scenes:
        meta = prepare(scene, args, binary, env) if not args.report_only else json.loads(
            sorted((args.work / scene).glob("prep-*/meta.json"), key=lambda x: x.stat().st_mtime)[-1].read_text())
        runs = plan_runs(scene, int(refn[scene]), args.quick_repeats)
        only = set(x for x in args.only.split(",") if x)
        for run in runs:
            if args.report_only or (only and run["label"] not in only):
                rp = args.work / scene / "runs" / run["label"] / "run.json"
                if rp.exists():
                    rec = json.loads(rp.read_text())
                    rec.update({k: run[k] for k in ("role", "compare_to", "amp", "repeats", "every_scale")})
                    best_wall(rec)
                    records.append(rec)
                continue
            records.append(run_pardem(scene, run, meta, args, binary, env))
        if scene == "quick" and not args.no_lammps:
            if args.report_only or only:
                for label, N, start, amp, compare_to in LAMMPS_PLAN:
                    rp = args.work / "quick" / "lammps" / label / "run.json"
                    if rp.exists():
                        rec = json.loads(rp.read_text())
                        rec.update(amp=amp, compare_to=compare_to)
                        records.append(rec)
            else:
                records += lammps_runs(meta, args, env, prep_tc_min(meta) / 50)
    import platform
    rep = {"date": _dt.datetime.now().astimezone().isoformat(timespec="seconds"),
           "machine": f"{platform.node()}, nproc {os.cpu_count()}",
           "command": "tools/bench/accuracy.py " + " ".join(sys.argv[1:] if argv is None else argv),
           "binary": binary.name, "binary_sha": sha(binary.read_bytes(), 16), "np": args.np,
           "perturbation": "+amp (absolute, length units) on the x coordinate of one particle",
           "scenes": analyse(records)}
    out = args.out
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
    return 0


if __name__ == "__main__":
    sys.exit(main())
