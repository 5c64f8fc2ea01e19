"""tools/pyproject.toml: the package pardem_tools installs with pip into a fresh venv (Debian's
numpy, h5py and matplotlib through --system-site-packages; no network: --no-index
--no-build-isolation --no-deps, Debian's setuptools) and, editable, runs the checkout's code;
the installed commands work outside the checkout's tools/ (pardem-summary --help, pardem-submit
--dry-run jobs/quick.toml from the checkout: the same script as tools/pardem-submit writes) and
say so clearly outside any checkout. The batch template has one copy (package data that is a link
to jobs/slurm/pardem.sbatch); the scripts in tools/ are thin wrappers without sys.path edits.
(ctest tools_package: --scratch SCRATCH_DIR)"""
import os
import re
import shutil
import subprocess
import tomllib
from importlib import import_module

import pytest

from pardem_tools import submit


def sh(cmd, cwd=None, check=True):
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    print(" ".join(cmd), "->", r.returncode)
    print(r.stdout[-2000:], r.stderr[-2000:])
    if check:
        assert r.returncode == 0, r.stderr
    return r


def scripts(src):
    with open(os.path.join(src, "tools", "pyproject.toml"), "rb") as f:
        return tomllib.load(f)["project"]["scripts"]


@pytest.fixture(scope="module")
def venvs(src, scratch):
    """Two venvs in SCRATCH: "installed" (pip install tools) and "editable" (pip install -e tools)."""
    shutil.rmtree(scratch, ignore_errors=True)
    out = {}
    for name, how in (("installed", []), ("editable", ["-e"])):
        v = os.path.join(scratch, name)
        sh(["/usr/bin/python3", "-m", "venv", "--system-site-packages", v])
        sh([os.path.join(v, "bin", "pip"), "install", "--no-index", "--no-build-isolation", "--no-deps", "-q"]
           + how + [os.path.join(src, "tools")], cwd=scratch)
        out[name] = v
    return out


def test_template_is_jobs_slurm_pardem_sbatch(src):
    link = os.path.join(src, "tools", "pardem_tools", "data", "pardem.sbatch")
    assert os.path.realpath(link) == os.path.realpath(os.path.join(src, "jobs", "slurm", "pardem.sbatch"))
    assert submit.template() == open(os.path.join(src, "jobs", "slurm", "pardem.sbatch")).read()


def test_entry_points_and_wrappers(src):
    names = scripts(src)
    assert sorted(names) == ["pardem-ensemble", "pardem-figures", "pardem-jamming", "pardem-recompute",
                             "pardem-submit", "pardem-summary"]
    for name, target in names.items():
        module, func = target.split(":")
        assert callable(getattr(import_module(module), func)), target
        wrapper = open(os.path.join(src, "tools", name)).read()
        assert "from %s import %s" % (module, func) in wrapper and len(wrapper.splitlines()) <= 8, name


def test_no_sys_path_edits(src, sources):
    """No script in tools/ (nor a tools test) reaches the package through sys.path."""
    edits = [os.path.relpath(p, src) for top in ("tools", os.path.join("tests", "tools")) for p, text in sources(top)
             if re.search(r"sys\.path\.(insert|append)|sys\.path\s*=", text) and not p.endswith("test_package.py")]
    assert edits == [], edits


def test_installed_commands(venvs, src, tmp_path):
    v = venvs["installed"]
    where = sh([os.path.join(v, "bin", "python"), "-c", "import pardem_tools; print(pardem_tools.__file__)"],
               cwd=str(tmp_path)).stdout.strip()
    assert where.startswith(v + os.sep), where       # the installed copy, not the checkout's
    for name in scripts(src):
        r = sh([os.path.join(v, "bin", name), "--help"], cwd=str(tmp_path))
        assert r.stdout.startswith("usage: ") and name in r.stdout.splitlines()[0], name
    # from the checkout, outside tools/: the same batch script as the checkout's own tool writes
    ours = sh([os.path.join(v, "bin", "pardem-submit"), "--dry-run", "jobs/quick.toml"], cwd=src).stdout
    theirs = sh(["/usr/bin/python3", os.path.join(src, "tools", "pardem-submit"), "--dry-run", "jobs/quick.toml"],
                cwd=src).stdout
    assert ours == theirs and "#SBATCH" in ours and os.path.join(src, "build", "bin", "pardem-mpi") in ours
    # outside any checkout the default binary is unknown: a clear usage error, or --binary
    job = os.path.join(src, "jobs", "quick.toml")
    r = sh([os.path.join(v, "bin", "pardem-submit"), "--dry-run", job], cwd=str(tmp_path), check=False)
    assert r.returncode == 2 and "no pardem-mpi checkout found" in r.stderr and "--binary" in r.stderr, r.stderr
    r = sh([os.path.join(v, "bin", "pardem-submit"), "--dry-run", job, "--binary", "/opt/pardem-mpi"], cwd=str(tmp_path))
    assert "/opt/pardem-mpi" in r.stdout and r.stdout.count("\n") == ours.count("\n")
    r = sh([os.path.join(v, "bin", "pardem-ensemble"), "status"], cwd=str(tmp_path), check=False)
    assert r.returncode == 2 and "pardem-ensemble: no pardem-mpi checkout found" in r.stderr, r.stderr


def test_editable_install_runs_the_checkout(venvs, src, tmp_path):
    v = venvs["editable"]
    where = sh([os.path.join(v, "bin", "python"), "-c", "import pardem_tools; print(pardem_tools.__file__)"],
               cwd=str(tmp_path)).stdout.strip()
    assert where == os.path.join(src, "tools", "pardem_tools", "__init__.py"), where
    r = sh([os.path.join(v, "bin", "pardem-summary"), "--help"], cwd=str(tmp_path))
    assert r.stdout.startswith("usage: pardem-summary")
    r = sh([os.path.join(v, "bin", "pardem-submit"), "--dry-run", os.path.join(src, "jobs", "quick.toml")],
           cwd=str(tmp_path))
    assert os.path.join(src, "build", "bin", "pardem-mpi") in r.stdout   # the package's own checkout

