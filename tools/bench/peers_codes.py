"""peers.py's codes: how to set one up, run it on P ranks (interleaved repeats), and read its
time and final state."""
from __future__ import annotations

import re
import shutil
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

from bench_common import die, log, run, tail
from peers_inputs import lammps_input
from peers_laws import law_label, unsupported
from peers_scene import Scene

ALL_CODES = ("pardem", "lammps", "lammps-granular", "liggghts")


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

    def supports(self, scene: Scene) -> str:
        """'' if the code can run the base job's contact law, else why not (peers_laws)."""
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
        from pardem_tools.timeseries import TimeSeries
        f = TimeSeries(h5)
        kin = f["stress_kinetic"]
        p_contact = f["pressure"] - (kin[:, 0, 0] + kin[:, 1, 1] + kin[:, 2, 2]) / 3.0
        return {"L": float(f["box"][-1][axis]), "pressure0": float(p_contact[0]),
                "pressure": float(p_contact[-1]), "contacts": int(f["contacts"][-1]),
                "e_kin": float(f["e_kin"][-1]), "p_steps": [int(x) for x in f["step"]],
                "p_rows": [float(x) for x in p_contact]}
    except Exception as exc:  # the timing stands without it
        return {"note": f"no final state ({exc})"}


class Lammps(Code):
    name, label, exe, flavor = "lammps", "LAMMPS gran/hooke/history", "lmp", "lammps"

    def available(self):
        return "" if shutil.which(self.exe) else f"'{self.exe}' not found in PATH"

    def supports(self, scene):
        return unsupported(scene, self.flavor)

    def setup(self, scene, bench_dir):
        self.label = law_label(self.flavor, scene)  # the pair style that runs the job's law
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
                "e_kin": float(last["kineng"]), "p_steps": [int(r["step"]) for r in rows],
                "p_rows": [float(r["pv"]) for r in rows]}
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
