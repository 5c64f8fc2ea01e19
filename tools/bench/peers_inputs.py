"""peers.py's inputs: the timed pardem-mpi job, and the LAMMPS data file and LAMMPS / LIGGGHTS
inputs of the same scene and starting state."""
from __future__ import annotations

import os
import re
from pathlib import Path

from bench_common import die, log, run, tail, toml_table
from peers_laws import pair_lines
from peers_scene import Scene

THERMO_EVERY = 1000  # steps between analysis rows, the same for every code (pardem: output.every)


def pardem_job_text(scene: Scene, bench_dir: Path) -> str:
    """The timed pardem-mpi job: the packing, the base job's contact/damping/time/neighbor keys,
    one deform phase of exactly S steps."""
    j = scene.job
    tau_end = scene.steps * scene.dt / scene.period
    direction = scene.deform.get("direction", [0.0, 0.0, 1.0])
    parts = [
        "# Written by tools/bench/peers.py: the timed run of pardem-mpi (do not edit; re-run the\n"
        f"# script). Packing: {scene.csv}\n",
        toml_table("job", {"name": "peers-bench"}),
        toml_table("particles", {"density": scene.density,
                                 "start_from": os.path.relpath(scene.csv, bench_dir)}),
        toml_table("contact", j["contact"]),
        toml_table("damping", j.get("damping", {})),
        toml_table("time", j["time"]),
        toml_table("neighbors", {"skin": scene.skin}),
    ]
    if "safety" in j:
        parts.append(toml_table("safety", j["safety"]))
    parts += [
        toml_table("output", {"every": THERMO_EVERY, "progress_seconds": 0.0}),
        toml_table("phase", {"name": "bench", "kind": "deform", "direction": direction,
                             "volume_fraction_max": scene.deform["volume_fraction_max"],
                             "period": scene.period, "tau_begin": 0.0, "tau_end": tau_end},
                   array=True),
    ]
    return "\n".join(parts)


def pardem_check(bench_dir: Path, pardem_bin: Path, env: dict, timeout: float) -> dict:
    """pardem-mpi --check of bench.toml: its dt line and the steps of the bench phase."""
    rc, out = run([str(pardem_bin), "bench.toml", "--check"], bench_dir, bench_dir / "check.log",
                  env, timeout)
    if rc != 0:
        die(f"pardem-mpi rejected the benchmark job {bench_dir / 'bench.toml'} (exit {rc}):\n{tail(out)}")
    dt = re.search(r"^dt = (\S+) = tc_min", out, re.M)
    steps = re.search(r"^phase bench\s+deform\s+(\d+) steps", out, re.M)
    if not dt or not steps:
        die(f"cannot find the 'dt = ' or the 'phase bench ... steps' line in {bench_dir / 'check.log'}")
    return {"dt": float(dt.group(1)), "steps": int(steps.group(1)), "text": out}


def write_pardem_job(scene: Scene, meta: dict, bench_dir: Path, pardem_bin: Path, env: dict,
                     timeout: float) -> None:
    """Fixes scene.dt (full precision) and writes bench.toml so that the phase is exactly S steps."""
    # dt is needed for tau_end, and pardem-mpi prints it with 6 digits only: take the time series'
    # full-precision value of the packing run and check it against the benchmark job's own line.
    scene.dt = meta.get("dt_h5") or 0.0
    if not scene.dt:  # no full-precision dt yet: a provisional one, to read the dt pardem-mpi prints
        scene.dt = scene.period / scene.steps * 0.5
        (bench_dir / "bench.toml").write_text(pardem_job_text(scene, bench_dir))
        scene.dt = pardem_check(bench_dir, pardem_bin, env, timeout)["dt"]
        scene.job = dict(scene.job, time={"dt": scene.dt})  # then every code uses these digits
        log(f"note: no full-precision dt in the packing's time series; using dt = {scene.dt!r} "
            "explicitly ([time] dt) in the pardem-mpi job")
    (bench_dir / "bench.toml").write_text(pardem_job_text(scene, bench_dir))
    chk = pardem_check(bench_dir, pardem_bin, env, timeout)
    if abs(chk["dt"] / scene.dt - 1.0) > 1e-5:
        die(f"the benchmark job's dt {chk['dt']} differs from the packing's {scene.dt}")
    if chk["steps"] != scene.steps:
        die(f"the benchmark phase has {chk['steps']} steps, not {scene.steps} (tau_end rounding)")


# ---------------------------------------------------------------------------------------------
# The LAMMPS data file and the LAMMPS / LIGGGHTS inputs

def write_lammps_data(scene: Scene, rows: list[list[str]], path: Path) -> None:
    """atom_style sphere (LIGGGHTS: granular, same columns): id type diameter density x y z, box
    0..L, and the Velocities section vx vy vz wx wy wz. pardem-mpi's ids start at 0, LAMMPS's at 1."""
    lines = [f"pardem-mpi packing {scene.csv} (peers.py)", "", f"{len(rows)} atoms",
             "1 atom types", ""]
    lines += [f"0 {L!r} {a}lo {a}hi" for a, L in zip("xyz", scene.box)]
    lines += ["", "Atoms # sphere", ""]
    dens = repr(scene.density)
    lines += [f"{int(r[0]) + 1} 1 {2.0 * float(r[1])!r} {dens} {r[2]} {r[3]} {r[4]}" for r in rows]
    lines += ["", "Velocities", ""]
    lines += [f"{int(r[0]) + 1} {' '.join(r[5:11])}" for r in rows]
    path.write_text("\n".join(lines) + "\n")


def lammps_input(scene: Scene, flavor: str) -> str:
    """The timed run for LAMMPS (flavor lammps, lammps-granular) or LIGGGHTS (liggghts)."""
    lig = flavor == "liggghts"
    ax = "xyz"[scene.axis]
    gbt = float(scene.damping.get("translational", 0.0))
    L0 = scene.box[scene.axis]
    head = [f"# Written by tools/bench/peers.py ({flavor}): {scene.n} spheres, {scene.steps} steps of",
            f"# {scene.lz_path()}, remapped affinely, velocities peculiar.",
            "units lj", "dimension 3", "boundary p p p", "newton off",
            "atom_style granular" if lig else "atom_style sphere",
            "atom_modify map array",
            "communicate single vel yes" if lig else "comm_modify vel yes",
            "read_data ../../data.lmp", ""]  # run from runs/<run>/
    path = [f"variable dt equal {scene.dt!r}", f"variable T equal {scene.period!r}",
            f"variable L0 equal {L0!r}", f"variable e equal {scene.e!r}",
            "variable t equal elapsed*v_dt",
            "# fix deform 'variable': v_dL = change of the box length since the start, v_rL = its rate",
            "variable dL equal -v_L0*v_e*(1-cos(2*PI*v_t/v_T))/2",
            "variable rL equal -v_L0*v_e*PI/v_T*sin(2*PI*v_t/v_T)",
            "variable Lexp equal v_L0+v_dL", ""]
    damping = [f"fix damp all viscous {gbt!r}"]
    if float(scene.damping.get("rotational", 0.0)) > 0:
        damping.insert(0, f"# rotational background damping {scene.damping['rotational']} of "
                          "pardem-mpi: no per-particle equivalent here (fix viscous is translation only)")
    body = [f"neighbor {scene.skin!r} bin", "neigh_modify delay 0 every 1 check yes",
            "fix integrate all nve/sphere", *damping,
            f"fix strain all deform 1 {ax} variable v_dL v_rL remap x", "",
            "# analysis at the same cadence as pardem-mpi's time series",
            "compute pv all pressure thermo_temp virial",
            "compute cc all contact/atom", "compute nc all reduce sum c_cc",
            "variable contacts equal c_nc/2",
            f"thermo_style custom step elapsed l{ax} v_Lexp c_pv v_contacts ke atoms",
            "thermo_modify norm no format float %.10g",
            f"thermo {THERMO_EVERY}", f"timestep {scene.dt!r}", f"run {scene.steps}", ""]
    return "\n".join(head + path + pair_lines(scene, flavor) + [""] + body)
