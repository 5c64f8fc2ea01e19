"""accuracy.py's LAMMPS runs: gran/hooke/history on the quick scene's packing at a few dt, a
LAMMPS reference and perturbed LAMMPS runs (the input of tools/bench/peers.py, over the full cycle)."""
from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import bench_common
import peers_inputs
import peers_scene
from accuracy_plan import REPO, SCENES, log, sha
from accuracy_runs import perturbed_csv, timed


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
    sc = peers_scene.load_scene(REPO / SCENES["quick"]["job"], 0, 1)
    box, rows = peers_scene.read_particles(Path(meta["csv"]))
    sc.n = len(rows)
    peers_scene.set_scene_state(sc, {"csv": meta["csv"]}, rows, box)
    tc_min = dt_tc50 * 50.0
    T = sc.period
    out = []
    for label, N, start, amp, compare_to in LAMMPS_PLAN:
        rdir = args.work / "quick" / "lammps" / label
        rdir.mkdir(parents=True, exist_ok=True)
        csv = Path(meta["csv"]) if start == "base" else perturbed_csv(meta, start, amp)
        b2, rows2 = peers_scene.read_particles(csv)
        sc.csv = csv
        peers_inputs.write_lammps_data(sc, rows2, rdir / "data.lmp")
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
            rec["error"] = f"exit {rc}; " + bench_common.tail(body or text_out, 4)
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
    L += peers_inputs.pair_lines(sc, "lammps")
    L += ["", f"neighbor {sc.skin!r} bin", "neigh_modify delay 0 every 1 check yes",
          "fix integrate all nve/sphere", f"fix damp all viscous {gbt!r}",
          f"fix strain all deform 1 {ax} variable v_dL v_rL remap x", "",
          "# full pressure tensor (kinetic + virial), as pardem-mpi's stress",
          "compute pt all pressure thermo_temp",
          "thermo_style custom step v_tau l" + ax + " c_pt[1] c_pt[2] c_pt[3] c_pt[4] c_pt[5] c_pt[6]",
          "thermo_modify norm no format float %.15g",
          f"thermo {every}", f"timestep {sc.dt!r}", f"run {steps}", ""]
    return "\n".join(L)
