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

How each peer's parameters map to pardem-mpi's (and what cannot be mapped): tools/bench/README.md.
Run with /usr/bin/python3 (Debian's, which has h5py); --help lists the options.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import hashlib
import json
import math
import os
import platform
import re
import shutil
import signal
import statistics
import subprocess
import sys
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
DEFAULT_JOB = REPO / "jobs" / "uniaxial.toml"
DEFAULT_BIN = REPO / "build" / "bin" / "pardem-mpi"
ALL_CODES = ("pardem", "lammps", "lammps-granular", "liggghts")
DEFAULT_CODES = "pardem,lammps,liggghts"
THERMO_EVERY = 1000  # steps between analysis rows, the same for every code (pardem: output.every)


# ---------------------------------------------------------------------------------------------
# Small helpers

def die(msg: str) -> None:
    print(f"peers.py: error: {msg}", file=sys.stderr)
    sys.exit(1)


def log(msg: str) -> None:
    print(msg, flush=True)


def toml_value(v) -> str:
    """A Python scalar or list as TOML (floats with repr, so nothing is rounded)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)  # a JSON string is a valid TOML basic string
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    raise TypeError(f"no TOML form for {v!r}")


def toml_table(name: str, items: dict, array: bool = False) -> str:
    """[name] (or [[name]] with array) and its key = value lines."""
    head = f"[[{name}]]" if array else f"[{name}]"
    return head + "\n" + "".join(f"{k} = {toml_value(v)}\n" for k, v in items.items())


def short_hash(*parts) -> str:
    return hashlib.sha256(json.dumps(parts, sort_keys=True, default=str).encode()).hexdigest()[:10]


def mpi_env() -> dict:
    """The environment of tools/mpi-env.sh (Open MPI as root, oversubscription, shared-memory
    transport), taken from the script itself so that there is one source of truth."""
    out = subprocess.run(["bash", "-c", f"source {REPO / 'tools' / 'mpi-env.sh'} && env -0"],
                         capture_output=True, check=True).stdout
    env = dict(item.split("=", 1) for item in out.decode().split("\0") if "=" in item)
    env["OMP_NUM_THREADS"] = "1"  # one thread per rank for every code
    return env


def run(cmd: list[str], cwd: Path, logfile: Path, env: dict, timeout: float) -> tuple[int | None, str]:
    """Runs cmd in cwd, stdout+stderr to logfile; returns (exit status, None if it timed out; output
    text). The command gets its own process group, so that a timeout ends mpirun and its ranks,
    and nothing else."""
    with open(logfile, "w") as f:
        f.write("# " + " ".join(cmd) + "\n")
        f.flush()
        proc = subprocess.Popen(cmd, cwd=cwd, stdout=f, stderr=subprocess.STDOUT, env=env,
                                start_new_session=True)
        try:
            rc = proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGTERM)
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
            rc = None
    text = logfile.read_text(errors="replace")
    if rc is None:
        text += f"\npeers.py: timed out after {timeout:g} s and stopped\n"
    return rc, text


def tail(text: str, n: int = 8) -> str:
    return "\n".join("    " + line for line in text.strip().splitlines()[-n:])


# ---------------------------------------------------------------------------------------------
# The scene: everything the codes must agree on, taken from the base job file

@dataclass
class Scene:
    job_text: str           # the base job (jobs/uniaxial.toml)
    job: dict               # ... parsed
    n: int                  # particles
    steps: int              # timed steps S
    deform: dict            # the base job's first deform phase (direction, volume_fraction_max, period)
    # Filled from the packing:
    csv: Path | None = None
    box: tuple = ()
    v0: float = 0.0         # volume fraction of the packing
    dt: float = 0.0         # pardem-mpi's dt (tc_min / 50 of the packing), used by every code
    axis: int = 2           # the loaded axis
    e: float = 0.0          # engineering strain amplitude at tau = 0.5: 1 - v0 / v_max

    @property
    def contact(self) -> dict:
        return self.job["contact"]

    @property
    def damping(self) -> dict:
        return self.job.get("damping", {})

    @property
    def density(self) -> float:
        return float(self.job["particles"]["density"])

    @property
    def skin(self) -> float:
        p = self.job["particles"]
        return float(self.job.get("neighbors", {}).get("skin", 0.1 * p.get("radius_mean", 1.0)))

    @property
    def period(self) -> float:
        return float(self.deform["period"])

    def m_eff_mean(self) -> float:
        """Reduced mass of the mean pair (both radii = radius_mean): LAMMPS's and LIGGGHTS's
        mass-scaled dampings are set so that they equal pardem-mpi's for this pair."""
        r = float(self.job["particles"].get("radius_mean", 1.0))
        return 0.5 * self.density * 4.0 / 3.0 * math.pi * r**3

    def lz_path(self) -> str:
        return (f"L_{'xyz'[self.axis]}(t) = {self.box[self.axis]:.6g} (1 - {self.e:.6g} "
                f"(1 - cos(2 pi t / {self.period:g})) / 2)")


def load_scene(job_path: Path, n: int, steps: int) -> Scene:
    text = job_path.read_text()
    job = tomllib.loads(text)
    deforms = [p for p in job.get("phase", []) if p.get("kind") == "deform"]
    if not deforms:
        die(f"{job_path}: has no deform phase to take the strain path from")
    d = deforms[0]
    direction = d.get("direction", [0.0, 0.0, 1.0])
    loaded = [a for a in range(3) if direction[a] != 0]
    if len(loaded) != 1:
        die(f"{job_path}: phase '{d['name']}': only a uniaxial direction (one non-zero weight) is "
            f"supported by the peers' inputs, got {direction}")
    if "volume_fraction_max" not in d:
        die(f"{job_path}: phase '{d['name']}': needs volume_fraction_max (strain_amplitude is not "
            "supported here)")
    scene = Scene(job_text=text, job=job, n=n, steps=steps, deform=d)
    scene.axis = loaded[0]
    return scene


# ---------------------------------------------------------------------------------------------
# Step 1: the packing (pardem-mpi, the base job's phases before the first deform phase)

def prep_job_text(scene: Scene) -> str:
    """The base job's text cut just before the [[phase]] table of its first deform phase, so that
    everything else (comments included) stays identical."""
    text = scene.job_text
    name = scene.deform["name"]
    m = re.search(r'^\s*name\s*=\s*"' + re.escape(name) + r'"', text, re.M)
    if not m:
        die(f"cannot find the phase name = \"{name}\" in the base job text")
    cut = text.rfind("[[phase]]", 0, m.start())
    derived = text[:cut].rstrip() + "\n"
    phases = tomllib.loads(derived).get("phase", [])
    if not phases or any(p.get("kind") == "deform" for p in phases):
        die("cutting the base job before its first deform phase left no preparation phases")
    return derived


def prepare_packing(scene: Scene, args, pardem_bin: Path, env: dict) -> dict:
    """Runs (or reuses) the preparation; returns its metadata (csv path, dt, relax status)."""
    text = prep_job_text(scene)
    sets = [f"particles.count={scene.n}", "output.particle_files=true",
            "output.progress_seconds=0"] + list(args.prep_set)
    key = short_hash(text, sets)
    pdir = args.work / "prep" / f"n{scene.n}-{key}"
    meta_path = pdir / "meta.json"
    if meta_path.exists() and not args.fresh:
        meta = json.loads(meta_path.read_text())
        log(f"packing: reusing {meta['csv']} (prepared {meta['date']}; --fresh to redo)")
        return meta
    if pdir.exists():
        shutil.rmtree(pdir)
    pdir.mkdir(parents=True)
    (pdir / "prep.toml").write_text(text)
    last = tomllib.loads(text)["phase"][-1]["name"]
    cmd = ["mpirun", "-np", str(args.prep_ranks)] + args.mpirun_args + [
        str(pardem_bin), "prep.toml", "--output", "out"]
    for s in sets:
        cmd += ["--set", s]
    log(f"packing: preparing N = {scene.n} with pardem-mpi on {args.prep_ranks} ranks "
        f"(phases of {args.job.name} before '{scene.deform['name']}') ...")
    t0 = time.time()
    rc, out = run(cmd, pdir, pdir / "prep.log", env, args.timeout)
    csv = pdir / "out" / f"particles-{last}.csv"
    if rc != 0 or not csv.exists():
        die(f"the preparation failed (exit {rc}), see {pdir / 'prep.log'}:\n{tail(out)}")
    relax = [ln for ln in out.splitlines() if re.match(r"phase \S+: (relaxed|reached)", ln)]
    meta = {"csv": str(csv), "date": _dt.datetime.now().isoformat(timespec="seconds"),
            "command": " ".join(cmd), "wall_s": round(time.time() - t0, 1),
            "relax": relax[-1] if relax else "", "dt_h5": h5_dt(pdir / "out" / "timeseries.h5"),
            "binary_sha256": hashlib.sha256(pardem_bin.read_bytes()).hexdigest()[:16]}
    meta_path.write_text(json.dumps(meta, indent=1))
    log(f"packing: done in {meta['wall_s']} s; {meta['relax'] or 'no relax criterion line'}")
    return meta


def h5_dt(path: Path) -> float | None:
    """pardem-mpi's dt at full precision (the 'dt' attribute of its time series), if readable."""
    try:
        import h5py
        with h5py.File(path, "r") as f:
            return float(f.attrs["dt"])
    except Exception:  # no h5py or no file: the 6-digit "dt = ..." line is used instead
        return None


def read_particles(csv: Path) -> tuple[tuple, list[list[str]]]:
    """The particle CSV: box lengths and rows of strings (kept as text: no rounding on the way)."""
    box, rows, header = None, [], None
    for line in csv.read_text().splitlines():
        if line.startswith("#"):
            w = line[1:].split()
            if w and w[0] == "box":
                box = tuple(float(x) for x in w[1:4])
        elif line.strip():
            if header is None:
                header = [c.strip() for c in line.split(",")]
                need = ["id", "radius", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz"]
                if header != need:
                    die(f"{csv}: expected the columns {','.join(need)}, got {line}")
            else:
                rows.append([c.strip() for c in line.split(",")])
    if box is None or not rows:
        die(f"{csv}: no '# box' line or no particles")
    return box, rows


# ---------------------------------------------------------------------------------------------
# Step 2 and 3: the common starting state and the pardem-mpi benchmark job

def set_scene_state(scene: Scene, meta: dict, rows: list[list[str]], box: tuple) -> None:
    scene.csv = Path(meta["csv"])
    scene.box = box
    solid = sum(4.0 / 3.0 * math.pi * float(r[1]) ** 3 for r in rows)
    scene.v0 = solid / (box[0] * box[1] * box[2])
    vmax = float(scene.deform["volume_fraction_max"])
    if not vmax > scene.v0:
        die(f"volume_fraction_max = {vmax} must exceed the packing's volume fraction {scene.v0:.4f}")
    scene.e = 1.0 - scene.v0 / vmax  # uniaxial: L(0.5) / L0 = v0 / v_max (pardem-mpi's amplitude)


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
    if not scene.dt:  # first pass with a placeholder to read the printed dt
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


def pair_lines(scene: Scene, flavor: str) -> list[str]:
    """The contact law in each code's syntax (README: 'Parameter mapping')."""
    c = scene.contact
    kn, kt = float(c["kn"]), float(c.get("kt", 0.0))
    gn, gt, mu = float(c.get("gamma_n", 0.0)), float(c.get("gamma_t", 0.0)), float(c.get("mu", 0.0))
    meff = scene.m_eff_mean()
    if flavor == "lammps":
        # gran/hooke/history's dampings are mass-scaled (force = m_eff gamma v): exact for the mean
        # pair only. dampflag 1 = tangential damping on.
        return [f"# gamma_n, gamma_t = pardem-mpi's {gn:g}, {gt:g} divided by m_eff = {meff:.6g} "
                "(the mean pair, r = radius_mean)",
                f"pair_style gran/hooke/history {kn!r} {kt!r} {gn / meff!r} {gt / meff!r} {mu!r} 1",
                "pair_coeff * *"]
    if flavor == "lammps-granular":
        # pair granular: 'damping velocity' = absolute normal damping eta_n; the tangential one is
        # x_gamma_t * eta_n. Exact for every pair.
        xgt = gt / gn if gn > 0 else 0.0
        return ["pair_style granular",
                f"pair_coeff * * hooke {kn!r} {gn!r} tangential linear_history {kt!r} {xgt!r} "
                f"{mu!r} damping velocity"]
    if flavor == "liggghts":
        # hooke/stiffness with absolute_damping on: force = gamma v, as pardem-mpi's (exact).
        return [f"fix m1 all property/global kn peratomtypepair 1 {kn!r}",
                f"fix m2 all property/global kt peratomtypepair 1 {kt!r}",
                f"fix m3 all property/global gamman_abs peratomtypepair 1 {gn!r}",
                f"fix m4 all property/global gammat_abs peratomtypepair 1 {gt!r}",
                f"fix m5 all property/global coefficientFriction peratomtypepair 1 {mu!r}",
                "pair_style gran model hooke/stiffness tangential history absolute_damping on "
                "tangential_damping on",
                "pair_coeff * *"]
    raise ValueError(flavor)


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


# ---------------------------------------------------------------------------------------------
# The codes: how to set one up, run it on P ranks, and read its time and final state

@dataclass
class Outcome:
    ok: bool
    seconds: float = float("nan")
    steps: int = 0
    physics: dict = field(default_factory=dict)  # lz, pressure (contact part), contacts, e_kin, rebuilds
    error: str = ""


class Code:
    name = ""
    label = ""

    def available(self) -> str:
        """'' if the code can run, else why not."""
        return ""

    def setup(self, scene: Scene, bench_dir: Path) -> None:
        pass

    def command(self, ranks: int, run_dir: Path) -> list[str]:
        raise NotImplementedError

    def parse(self, text: str, run_dir: Path, scene: Scene, ranks: int) -> Outcome:
        raise NotImplementedError

    def version(self) -> str:
        return ""


class Pardem(Code):
    name, label = "pardem", "pardem-mpi"

    def __init__(self, binary: Path):
        self.binary = binary

    def command(self, ranks, run_dir):
        return [str(self.binary), "../../bench.toml", "--output", "out"]

    def version(self):
        out = subprocess.run([str(self.binary), "--version"], capture_output=True, text=True)
        return out.stdout.strip()

    def parse(self, text, run_dir, scene, ranks):
        m = re.search(r"^done: (\d+) steps in ([0-9.eE+-]+) s wall.*?(\d+) rebuilds", text, re.M)
        if not m:
            return Outcome(False, error="no 'done: N steps in X s wall' line")
        phys = {"rebuilds": int(m.group(3))}
        phys.update(pardem_final_state(run_dir / "out" / "timeseries.h5", scene.axis))
        return Outcome(True, float(m.group(2)), int(m.group(1)), phys)


def pardem_final_state(h5: Path, axis: int) -> dict:
    """From the time series: box length, contact part of the pressure (also at step 0), contacts
    and translational kinetic energy of the last row."""
    try:
        import h5py
        with h5py.File(h5, "r") as f:
            kin = f["stress_kinetic"][:]
            p_contact = f["pressure"][:] - (kin[:, 0, 0] + kin[:, 1, 1] + kin[:, 2, 2]) / 3.0
            return {"L": float(f["box"][-1][axis]), "pressure0": float(p_contact[0]),
                    "pressure": float(p_contact[-1]), "contacts": int(f["contacts"][-1]),
                    "e_kin": float(f["e_kin"][-1])}
    except Exception as exc:  # the timing stands without it
        return {"note": f"no final state ({exc})"}


class Lammps(Code):
    name, label, exe, flavor = "lammps", "LAMMPS gran/hooke/history", "lmp", "lammps"

    def available(self):
        return "" if shutil.which(self.exe) else f"'{self.exe}' not found in PATH"

    def setup(self, scene, bench_dir):
        (bench_dir / f"in.{self.name}").write_text(lammps_input(scene, self.flavor))

    def command(self, ranks, run_dir):
        # The screen copy goes to stdout.log: it holds the ERROR line when a run aborts before the
        # log file is flushed.
        return [self.exe, "-in", f"../../in.{self.name}", "-log", "log.lammps", "-nocite"]

    def version(self):
        out = subprocess.run([self.exe, "-h"], capture_output=True, text=True).stdout
        m = re.search(r"Large-scale Atomic/Molecular Massively Parallel Simulator - (.*)", out)
        return "LAMMPS " + m.group(1).strip() if m else "LAMMPS (unknown version)"

    def parse(self, text, run_dir, scene, ranks):
        logf = run_dir / "log.lammps"
        body = logf.read_text(errors="replace") if logf.exists() else text
        m = re.search(r"^Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps", body, re.M)
        if not m:
            err = re.findall(r"^ERROR.*$", body + "\n" + text, re.M)
            return Outcome(False, error=err[0] if err else "no 'Loop time of' line")
        if int(m.group(2)) != ranks:
            return Outcome(False, error=f"ran on {m.group(2)} procs, not {ranks}")
        phys = thermo_final_state(body, scene.axis)
        nb = re.search(r"^Neighbor list builds = (\d+)", body, re.M)
        if nb:
            phys["rebuilds"] = int(nb.group(1))
        return Outcome(True, float(m.group(1)), int(m.group(3)), phys)


class LammpsGranular(Lammps):
    name, label, flavor = "lammps-granular", "LAMMPS granular (absolute damping)", "lammps-granular"


class Liggghts(Lammps):
    name, label, exe, flavor = "liggghts", "LIGGGHTS hooke/stiffness", "liggghts", "liggghts"

    def command(self, ranks, run_dir):
        return [self.exe, "-in", f"../../in.{self.name}", "-log", "log.lammps"]

    def version(self):
        try:  # LIGGGHTS prints its version when it starts, also on an empty input
            out = subprocess.run([self.exe, "-log", "none"], input="", capture_output=True,
                                 text=True, timeout=60).stdout
        except Exception:
            return "LIGGGHTS (unknown version)"
        m = re.search(r"LIGGGHTS \(Version ([^,)]*)", out)
        return m.group(1).strip() if m else "LIGGGHTS (unknown version)"


def thermo_final_state(log_text: str, axis: int) -> dict:
    """The first and last thermo rows of a LAMMPS/LIGGGHTS log (columns of lammps_input)."""
    header, rows = None, []
    for line in log_text.splitlines():
        w = line.split()
        if w and w[0] == "Step":
            header = [re.sub(r"^[vc]_", "", x).lower() for x in w]
        elif header and len(w) == len(header) and w[0].isdigit():
            rows.append(dict(zip(header, w)))
        elif line.startswith("Loop time"):
            header = None
    if not rows:
        return {"note": "no thermo rows"}
    first, last = rows[0], rows[-1]
    try:
        return {"L": float(last["l" + "xyz"[axis]]), "pressure0": float(first["pv"]),
                "pressure": float(last["pv"]), "contacts": int(round(float(last["contacts"]))),
                "e_kin": float(last["kineng"])}
    except (KeyError, ValueError) as exc:
        return {"note": f"thermo row unreadable ({exc})"}


def make_codes(names: list[str], pardem_bin: Path) -> list[Code]:
    table = {"pardem": lambda: Pardem(pardem_bin), "lammps": Lammps,
             "lammps-granular": LammpsGranular, "liggghts": Liggghts}
    unknown = [n for n in names if n not in table]
    if unknown:
        die(f"--codes: unknown {', '.join(unknown)} (known: {', '.join(ALL_CODES)})")
    if "pardem" not in names:
        die("--codes must include pardem (the ratios and the physics check are against it)")
    return [table[n]() for n in names]


# ---------------------------------------------------------------------------------------------
# Step 5: the interleaved runs

def run_all(codes: list[Code], scene: Scene, args, bench_dir: Path, env: dict) -> list[dict]:
    """Every (repeat, ranks, code), codes interleaved; one record per run."""
    records = []
    total = args.repeats * len(args.ranks) * len(codes)
    k = 0
    for rep in range(1, args.repeats + 1):
        for ranks in args.ranks:
            for code in codes:
                k += 1
                run_dir = bench_dir / "runs" / f"{code.name}-np{ranks}-r{rep}"
                if run_dir.exists():
                    shutil.rmtree(run_dir)
                run_dir.mkdir(parents=True)
                cmd = ["mpirun", "-np", str(ranks)] + args.mpirun_args + code.command(ranks, run_dir)
                rc, text = run(cmd, run_dir, run_dir / "stdout.log", env, args.timeout)
                res = code.parse(text, run_dir, scene, ranks)
                if rc is None:
                    res = Outcome(False, error=f"timed out after {args.timeout:g} s (--timeout)")
                if res.ok and res.steps != scene.steps:
                    res = Outcome(False, error=f"ran {res.steps} steps, not {scene.steps}")
                if rc != 0 and res.ok:
                    res = Outcome(False, error=f"exit status {rc}")
                if not res.ok and not res.error:
                    res.error = f"exit status {rc}"
                rate = scene.n * scene.steps / (res.seconds * ranks) if res.ok else float("nan")
                records.append({"code": code.name, "ranks": ranks, "repeat": rep, "ok": res.ok,
                                "seconds": res.seconds, "rate_per_core": rate,
                                "physics": res.physics, "error": res.error,
                                "dir": str(run_dir), "command": " ".join(cmd)})
                status = (f"{res.seconds:8.2f} s  {rate:.3e} particle-steps/s/core" if res.ok
                          else f"FAILED: {res.error} ({run_dir}/stdout.log)")
                log(f"[{k:>3}/{total}] {code.name:<16} np {ranks}  repeat {rep}: {status}")
                if not res.ok and rc != 0:
                    log(tail(text, 4))
    return records


# ---------------------------------------------------------------------------------------------
# Step 5: statistics and reports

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
                p["dp_rel"] = p["pressure"] / q["pressure"] - 1.0
                p["dcontacts_rel"] = p["contacts"] / q["contacts"] - 1.0
            rows.append({"code": c.name, "ranks": ranks, **p})
    return rows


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
          "contact (virial) pressure (p0: at step 0, the same packing in every code), contacts, "
          "translational kinetic energy, neighbor-list builds; relative difference to pardem-mpi "
          "in brackets.", "",
          f"| code | ranks | L{ax} | p0 | pressure | contacts | E_kin | rebuilds |",
          "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for r in report["physics"]:
        def rel(key):
            return f" ({r[key]:+.2e})" if key in r else ""
        cells = [r["code"], r["ranks"], f"{r['L']:.10g}{rel('dL_rel')}", f"{r['pressure0']:.6g}",
                 f"{r['pressure']:.6g}{rel('dp_rel')}", f"{r['contacts']}{rel('dcontacts_rel')}",
                 f"{r['e_kin']:.4g}", r.get("rebuilds", "-")]
        L.append("| " + " | ".join(str(x) for x in cells) + " |")
    L += ["", "## Scene", ""] + [f"- {s}" for s in report["scene_notes"]]
    L += ["", "## Notes", ""] + [f"- {s}" for s in report["notes"] or ["none"]]
    return "\n".join(L) + "\n"


def scene_notes(scene: Scene, meta: dict) -> list[str]:
    c, d = scene.contact, scene.damping
    meff = scene.m_eff_mean()
    return [
        f"packing: {scene.n} spheres, box {' x '.join(f'{x:.6g}' for x in scene.box)}, volume "
        f"fraction v0 = {scene.v0:.6f}; prepared by `{meta['command']}` ({meta['relax']})",
        f"contacts: kn = {c['kn']}, kt = {c.get('kt', 0)}, gamma_n = {c.get('gamma_n', 0)}, "
        f"gamma_t = {c.get('gamma_t', 0)} (force = -gamma v), mu = {c.get('mu', 0)}; density "
        f"{scene.density}",
        f"background damping: translational {d.get('translational', 0)} (all codes: fix viscous), "
        f"rotational {d.get('rotational', 0)} (pardem-mpi only: LAMMPS 2021 and LIGGGHTS 3.8 have "
        "no per-particle rotational viscous fix)",
        f"LAMMPS gran/hooke/history: its dampings are mass-scaled (force = m_eff gamma v): gamma_n, "
        f"gamma_t = {float(c.get('gamma_n', 0)) / meff:.6g}, {float(c.get('gamma_t', 0)) / meff:.6g} "
        f"= pardem-mpi's / m_eff, m_eff = {meff:.6g} of two spheres of radius "
        f"{scene.job['particles'].get('radius_mean', 1.0)}: exact for that pair only. LIGGGHTS "
        "hooke/stiffness (absolute_damping on) and LAMMPS pair granular (damping velocity) take "
        "pardem-mpi's values as they are.",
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


def prepare_inputs(args, codes: list[Code], pardem_bin: Path, env: dict) -> tuple[Scene, dict, Path]:
    """Steps 1-4: the packing, the common starting state, every code's input."""
    scene = load_scene(args.job.resolve(), args.n, args.steps)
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
    return scene, meta, bench_dir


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
        "scene_notes": scene_notes(scene, meta), "notes": notes, "runs": records,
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
    codes = drop_unavailable(make_codes(args.codes, pardem_bin), notes)
    scene, meta, bench_dir = prepare_inputs(args, codes, pardem_bin, env)
    records = run_all(codes, scene, args, bench_dir, env)
    report = build_report(args, argv, scene, meta, bench_dir, codes, records, machine, pardem_bin,
                          notes)
    write_report(report, args.out)
    return 1 if any(not r["ok"] for r in records) else 0


if __name__ == "__main__":
    sys.exit(main())
