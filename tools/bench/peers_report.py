"""peers.py's report: statistics over the repeats, ratios, the physics check, the machine and
the Markdown table."""
from __future__ import annotations

import datetime as _dt
import hashlib
import math
import os
import platform
import re
import statistics
import subprocess
from pathlib import Path

from bench_common import REPO
from peers_codes import Code
from peers_inputs import THERMO_EVERY
from peers_laws import law_notes
from peers_scene import Scene


def summarize(records: list[dict], codes: list[Code], ranks_list: list[int]) -> list[dict]:
    rows = []
    for code in codes:
        for ranks in ranks_list:
            rs = [r for r in records if r["code"] == code.name and r["ranks"] == ranks]
            good = [r["rate_per_core"] for r in rs if r["ok"]]
            row = {"code": code.name, "label": code.label, "ranks": ranks, "runs": len(good),
                   "failed": len(rs) - len(good)}
            if good:
                row.update(min=min(good), median=statistics.median(good), max=max(good),
                           seconds_median=statistics.median(r["seconds"] for r in rs if r["ok"]))
            rows.append(row)
    for row in rows:  # per-core rate relative to the same code on 1 rank (parallel efficiency)
        one = next((r for r in rows if r["code"] == row["code"] and r["ranks"] == 1 and "median" in r), None)
        if one and "median" in row:
            row["efficiency"] = row["median"] / one["median"]
    return rows


def ratios(summary: list[dict], codes: list[Code], ranks_list: list[int]) -> list[dict]:
    out = []
    for ranks in ranks_list:
        ours = next(r for r in summary if r["code"] == "pardem" and r["ranks"] == ranks)
        for code in codes:
            if code.name == "pardem":
                continue
            peer = next(r for r in summary if r["code"] == code.name and r["ranks"] == ranks)
            ok = "median" in ours and "median" in peer
            out.append({"ranks": ranks, "peer": code.name,
                        "ratio": ours["median"] / peer["median"] if ok else None})
    return out


def physics_check(records: list[dict], codes: list[Code], ranks_list: list[int]) -> list[dict]:
    """The final state of each code's first successful run per rank count, against pardem-mpi's."""
    rows = []
    for ranks in ranks_list:
        first = {c.name: next((r for r in records if r["code"] == c.name and r["ranks"] == ranks
                               and r["ok"] and "pressure" in r["physics"]), None) for c in codes}
        ref = first.get("pardem")
        for c in codes:
            rec = first[c.name]
            if not rec:
                continue
            p = dict(rec["physics"])
            if ref and c.name != "pardem":
                q = ref["physics"]
                p["dL_rel"] = p["L"] / q["L"] - 1.0
                p["dp0_rel"] = p["pressure0"] / q["pressure0"] - 1.0
                p["dp_rel"] = p["pressure"] / q["pressure"] - 1.0
                p["dcontacts_rel"] = p["contacts"] / q["contacts"] - 1.0
                p.update(row_pressures(p, q))
            rows.append({"code": c.name, "ranks": ranks, **p})
    return rows


def row_pressures(p: dict, q: dict) -> dict:
    """The largest relative difference of the contact pressure over the analysis rows (every
    THERMO_EVERY steps, step 0 included) that both runs have, and at which step."""
    ours = dict(zip(q.get("p_steps", []), q.get("p_rows", [])))
    diffs = [(abs(pr / ours[st] - 1.0), st) for st, pr in zip(p.get("p_steps", []), p.get("p_rows", []))
             if st in ours and ours[st] != 0.0]
    if not diffs:
        return {}
    worst = max(diffs)
    return {"dp_max_rel": worst[0], "dp_max_step": worst[1], "p_rows_compared": len(diffs)}


def machine_info() -> dict:
    model = ""
    try:
        m = re.search(r"^model name\s*:\s*(.*)$", Path("/proc/cpuinfo").read_text(), re.M)
        model = m.group(1).strip() if m else ""
    except OSError:
        pass
    load = os.getloadavg() if hasattr(os, "getloadavg") else ()
    return {"nproc": os.cpu_count(), "nproc_available": len(os.sched_getaffinity(0)),
            "cpu": model, "host": platform.node(), "kernel": platform.release(),
            "date": _dt.datetime.now().astimezone().isoformat(timespec="seconds"),
            "loadavg_at_start": [round(x, 2) for x in load]}


def source_info(pardem_bin: Path) -> dict:
    def git(*a):
        r = subprocess.run(["git", "-C", str(REPO), *a], capture_output=True, text=True)
        return r.stdout.strip() if r.returncode == 0 else ""
    return {"commit": git("rev-parse", "--short", "HEAD"),
            "modified_files": len([ln for ln in git("status", "--porcelain").splitlines() if ln]),
            "binary_sha256": hashlib.sha256(pardem_bin.read_bytes()).hexdigest()[:16]}


def fmt(x, spec=".3e"):
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, spec)


def markdown(report: dict) -> str:
    sc, mach = report["scene"], report["machine"]
    L = []
    L += [f"# pardem-mpi vs peers: {sc['n']} spheres, {sc['steps']} steps",
          "",
          f"{mach['date']} on {mach['host']}: {mach['cpu']}, nproc = {mach['nproc']} "
          f"(load average at start {mach['loadavg_at_start']}). Command: `{report['command']}`.",
          "",
          "Rate = particle-steps per second per core = N S / (loop time x ranks); min / median / "
          f"max over {report['repeats']} interleaved repeats. Efficiency = median per-core rate / "
          "the same code's on 1 rank.",
          "",
          "| code | version | ranks | runs | loop time (s, median) | rate min | rate median | "
          "rate max | efficiency |",
          "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for r in report["summary"]:
        runs = f"{r['runs']}" + (f" ({r['failed']} failed)" if r["failed"] else "")
        L.append(f"| {r['label']} | {report['versions'].get(r['code'], '')} | {r['ranks']} | {runs} | "
                 f"{fmt(r.get('seconds_median'), '.2f')} | {fmt(r.get('min'))} | "
                 f"{fmt(r.get('median'))} | {fmt(r.get('max'))} | {fmt(r.get('efficiency'), '.2f')} |")
    L += ["", "Ratio pardem-mpi / peer of the median per-core rates (> 1: pardem-mpi is faster):", "",
          "| ranks | peer | ratio |", "|---:|---|---:|"]
    L += [f"| {r['ranks']} | {r['peer']} | {fmt(r['ratio'], '.2f')} |" for r in report["ratios"]]
    ax = "xyz"[sc["axis"]]
    L += ["", f"Same scene? State after the last step (first run of each): box length L{ax}, "
          "contact (virial) pressure (p0: at step 0, the same packing in every code; the largest "
          f"difference to pardem-mpi's over the analysis rows every {THERMO_EVERY} steps), contacts, "
          "translational kinetic energy, neighbor-list builds; relative difference to pardem-mpi "
          "in brackets.", "",
          f"| code | ranks | L{ax} | p0 | pressure | max abs dp/p over the rows (step) | contacts | "
          "E_kin | rebuilds |",
          "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in report["physics"]:
        def rel(key):
            return f" ({r[key]:+.2e})" if key in r else ""
        cells = [r["code"], r["ranks"], f"{r['L']:.10g}{rel('dL_rel')}",
                 f"{r['pressure0']:.6g}{rel('dp0_rel')}",
                 f"{r['pressure']:.6g}{rel('dp_rel')}",
                 f"{r['dp_max_rel']:.2e} ({r['dp_max_step']}; {r['p_rows_compared']} rows)"
                 if "dp_max_rel" in r else "-", f"{r['contacts']}{rel('dcontacts_rel')}",
                 f"{r['e_kin']:.4g}", r.get("rebuilds", "-")]
        L.append("| " + " | ".join(str(x) for x in cells) + " |")
    L += ["", "## Scene", ""] + [f"- {s}" for s in report["scene_notes"]]
    L += ["", "## Notes", ""] + [f"- {s}" for s in report["notes"] or ["none"]]
    return "\n".join(L) + "\n"


def scene_notes(scene: Scene, meta: dict, codes: list[Code]) -> list[str]:
    d = scene.damping
    flavors = [getattr(c, "flavor", c.name) for c in codes]
    return [
        f"packing: {scene.n} spheres, box {' x '.join(f'{x:.6g}' for x in scene.box)}, volume "
        f"fraction v0 = {scene.v0:.6f}; prepared by `{meta['command']}` ({meta['relax']})",
        *law_notes(scene, flavors),
        f"background damping: translational {d.get('translational', 0)} (all codes: fix viscous), "
        f"rotational {d.get('rotational', 0)} (pardem-mpi only: LAMMPS 2021 and LIGGGHTS 3.8 have "
        "no per-particle rotational viscous fix)",
        f"time step dt = {scene.dt!r} (pardem-mpi's tc_min / 50 of the packing), S = {scene.steps} "
        f"steps = {scene.steps * scene.dt:.6g} time units, tau = 0 -> "
        f"{scene.steps * scene.dt / scene.period:.6g} of the period T = {scene.period:g}",
        f"strain path: {scene.lz_path()}, e = 1 - v0 / {scene.deform['volume_fraction_max']}; "
        "other lengths fixed; affine remap of positions, velocities peculiar (LAMMPS: fix deform "
        "variable, remap x)",
        f"neighbors: skin {scene.skin}, displacement check every step (LAMMPS: neighbor "
        f"{scene.skin} bin, neigh_modify delay 0 every 1 check yes); newton off everywhere "
        "(pairs across ranks computed on both)",
        f"analysis every {THERMO_EVERY} steps in every code (pardem-mpi: its time series; LAMMPS: "
        "thermo with virial pressure and contact count); one thread per rank (OMP_NUM_THREADS=1)",
        "timers: pardem-mpi's 'done: N steps in X s wall' (the step loop, with its step-0 analysis "
        "row); LAMMPS's and LIGGGHTS's 'Loop time of X' (the run without its setup)",
        "E_kin differs by a few % because the peers have no rotational background damping (and "
        "gran/hooke/history's mass-scaled damping); pressure and contacts agree much better",
    ]
