"""peers.py's scene: everything the codes must agree on, taken from the base job file, and the
packing (pardem-mpi, the base job's phases before the first deform phase; cached)."""
from __future__ import annotations

import datetime as _dt
import hashlib
import json
import math
import re
import time
import tomllib
from dataclasses import dataclass
from pathlib import Path

from bench_common import die, log, prep_dir, run, set_args, short_hash, tail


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

    @property
    def law(self) -> str:
        """pardem-mpi's contact law: "linear" (the default) or "hertz_mindlin"."""
        return str(self.contact.get("model", "linear"))

    def resistance(self, kind: str) -> dict | None:
        """Rolling (kind "rolling") or torsion ("torsion") resistance of the base job: k, gamma, mu
        (docs/physics.md, "Rolling and torsion resistance"), or None when the job has none."""
        c = self.contact
        if f"{kind}_stiffness" not in c:
            return None
        return {"k": float(c[f"{kind}_stiffness"]), "gamma": float(c.get(f"{kind}_damping", 0.0)),
                "mu": float(c.get(f"{kind}_friction", 0.0))}

    def hertz(self) -> dict:
        """The Hertz-Mindlin material (docs/physics.md, "Hertz-Mindlin"): E, nu, e and the derived
        E* = E / (2 (1 - nu^2)), G* = E / (4 (2 - nu) (1 + nu)), beta = ln e / sqrt(ln^2 e + pi^2)."""
        c = self.contact
        E, nu, e = float(c["youngs_modulus"]), float(c["poisson_ratio"]), float(c["restitution"])
        return {"E": E, "nu": nu, "e": e, "e_star": E / (2.0 * (1.0 - nu * nu)),
                "g_star": E / (4.0 * (2.0 - nu) * (1.0 + nu)),
                "beta": math.log(e) / math.sqrt(math.log(e) ** 2 + math.pi ** 2)}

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
    need = {"linear": ["kn"],
            "hertz_mindlin": ["youngs_modulus", "poisson_ratio", "restitution"]}.get(scene.law)
    if need is None:
        die(f"{job_path}: contact.model = \"{scene.law}\" is not known to the peers' inputs "
            "(linear, hertz_mindlin)")
    missing = [k for k in need if k not in scene.contact]
    if missing:
        die(f"{job_path}: contact.model = \"{scene.law}\" needs {', '.join(missing)} in [contact]")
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
    prep_dir(pdir, text)
    last = tomllib.loads(text)["phase"][-1]["name"]
    cmd = ["mpirun", "-np", str(args.prep_ranks)] + args.mpirun_args + [
        str(pardem_bin), "prep.toml", "--output", "out"] + set_args(sets)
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
        from pardem_tools.timeseries import TimeSeries
        return float(TimeSeries(path).attrs["dt"])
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


def set_scene_state(scene: Scene, meta: dict, rows: list[list[str]], box: tuple) -> None:
    scene.csv = Path(meta["csv"])
    scene.box = box
    solid = sum(4.0 / 3.0 * math.pi * float(r[1]) ** 3 for r in rows)
    scene.v0 = solid / (box[0] * box[1] * box[2])
    vmax = float(scene.deform["volume_fraction_max"])
    if not vmax > scene.v0:
        die(f"volume_fraction_max = {vmax} must exceed the packing's volume fraction {scene.v0:.4f}")
    scene.e = 1.0 - scene.v0 / vmax  # uniaxial: L(0.5) / L0 = v0 / v_max (pardem-mpi's amplitude)
