"""accuracy.py's pardem-mpi runs: waiting for an idle machine, the packing, perturbed starts,
the derived job of each run, and timed runs (cached by job text, start file and binary)."""
from __future__ import annotations

import datetime as _dt
import json
import os
import re
import shutil
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

import bench_common
import peers_scene
from accuracy_plan import REPO, SCENES, log, sha
from pardem_tools.timeseries import TimeSeries  # tools/bench/pardem_tools: a link to tools/pardem_tools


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
    sc = peers_scene.load_scene(job_path, 0, 1)
    n = int(sc.job["particles"]["count"])
    text = peers_scene.prep_job_text(sc)
    sets = ["output.particle_files=true", "output.progress_seconds=0"]
    key = sha(text + "\n".join(sets) + binary.name)
    pdir = args.work / scene / f"prep-{key}"
    meta_path = pdir / "meta.json"
    if meta_path.exists():
        meta = json.loads(meta_path.read_text())
        log(f"{scene}: packing {meta['csv']} (cached)")
        return meta
    bench_common.prep_dir(pdir, text)
    cmd = ["mpirun", "-np", str(args.np), str(binary), "prep.toml", "--output", "out"] + bench_common.set_args(sets)
    waited = wait_for_machine()
    log(f"{scene}: preparing the packing (N = {n}): {' '.join(cmd)}")
    rc, out = bench_common.run(cmd, pdir, pdir / "prep.log", env, args.timeout)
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
    return float(TimeSeries(Path(meta["csv"]).parent).attrs["tc_min"])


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
        bench_common.toml_table("job", {"name": f"acc-{scene}-{run['label']}"}),
        bench_common.toml_table("particles", {"density": float(base["particles"]["density"]),
                                       "start_from": os.path.relpath(csv, run_dir)}),
        bench_common.toml_table("contact", base["contact"]),
        bench_common.toml_table("damping", base.get("damping", {})),
        bench_common.toml_table("time", {"dt_over_tc": 1.0 / run["N"], "integrator": run["integrator"]}),
        bench_common.toml_table("neighbors", {"skin": float(run["skin"])}),
        bench_common.toml_table("output", {"every": every, "progress_seconds": 0.0}),
        bench_common.toml_table("checkpoint", {"at_phase_end": False}),
    ]
    for p in phases:
        p.pop("output_every", None)
        parts.append(bench_common.toml_table("phase", p, array=True))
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
    rc, out = bench_common.run(cmd, cwd, logfile, env, args.timeout)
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
        remaining = run["repeats"] - len(rec["walls"])
        if args.retime and len(clean_share) == 0 and run["role"] in ("sweep", "skin", "cadence"):
            remaining = max(remaining, 1)
        if remaining <= 0:
            best_wall(rec)
            return rec
        first = False
    else:
        (rdir / "job.toml").write_text(text)
        rec = {"scene": scene, **run, "key": key, "csv": str(csv), "walls": [], "ok": False,
               "dir": str(rdir), "conditions": []}
        remaining = run["repeats"]
        first = True
    for r in range(remaining):
        n = len(rec["walls"])
        out_dir = "out" if (first and r == 0) else f"out-r{n + 1}"
        cmd = ["mpirun", "-np", str(args.np), str(binary), "job.toml", "--output", out_dir]
        log(f"{scene} {run['label']} (timed run {n + 1}): {' '.join(cmd)}")
        rc, out, cond = timed(cmd, rdir, rdir / f"stdout-r{n + 1}.log", env, args, args.np)
        m = re.search(r"^done: (\d+) steps in ([0-9.]+) s wall.*?(\d+) rebuilds", out, re.M)
        if rc != 0 or not m:
            rec["error"] = f"exit {rc}; " + bench_common.tail(out, 4)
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
    fa, fb = TimeSeries(a), TimeSeries(b)
    return all(np.array_equal(fa[k], fb[k], equal_nan=True) for k in ("s_dev_signed", "pressure", "f_dev_signed", "step"))
