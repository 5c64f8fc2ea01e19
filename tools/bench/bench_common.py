"""Helpers of the benchmark scripts (peers.py, accuracy.py): error exit, log lines, TOML writing,
the MPI environment and runs with a time limit."""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

from pardem_tools.mpienv import env as _mpienv  # tools/bench/pardem_tools: a link to tools/pardem_tools

REPO = Path(__file__).resolve().parents[2]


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
    transport: pardem_tools.mpienv), one thread per rank for every code."""
    env = _mpienv()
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


def machine() -> str:
    """The `lscpu` model and vector flags, and the CPU count: quoted with every timing."""
    import re
    out = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
    model = re.search(r"Model name:\s*(.*)", out)
    flags = re.search(r"Flags:\s*(.*)", out)
    keep = [f for f in (flags.group(1).split() if flags else []) if f.startswith(("avx", "fma", "sse4"))]
    return f"{model.group(1).strip() if model else '?'} ({' '.join(keep)}), {os.cpu_count()} CPUs"


def tail(text: str, n: int = 8) -> str:
    return "\n".join("    " + line for line in text.strip().splitlines()[-n:])


def prep_dir(pdir: Path, job_text: str) -> None:
    """An empty folder pdir (a stale one is removed) holding the preparation job as prep.toml."""
    if pdir.exists():
        shutil.rmtree(pdir)
    pdir.mkdir(parents=True)
    (pdir / "prep.toml").write_text(job_text)


def set_args(sets: list[str]) -> list[str]:
    """--set KEY=VALUE for each of sets."""
    return [a for s in sets for a in ("--set", s)]
