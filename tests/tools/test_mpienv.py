"""pardem_tools.mpienv.env() is tools/mpi-env.sh for Python: the same variables with the same
values, from an environment without them and from one that sets some of them already (kept
except the oversubscription, as the script does). (ctest tools_mpienv)"""
import os
import subprocess

import pytest

from pardem_tools import mpienv

KEYS = ("OMPI_", "PARDEM_PYTHON")


def shell_env(src, base):
    out = subprocess.run(["bash", "-c", "source %s && env -0" % os.path.join(src, "tools", "mpi-env.sh")],
                         env=base, capture_output=True, check=True).stdout.decode()
    return dict(item.split("=", 1) for item in out.split("\0") if "=" in item)


def ours(e):
    return {k: v for k, v in e.items() if k.startswith(KEYS)}


@pytest.mark.parametrize("preset", [{}, {"OMPI_MCA_btl": "self,tcp", "OMPI_MCA_rmaps_base_oversubscribe": "0",
                                         "PARDEM_PYTHON": "/opt/python3", "OMPI_MCA_hwloc_base_binding_policy": "core"}])
def test_env_is_mpi_env_sh(src, preset):
    base = {k: v for k, v in os.environ.items() if not k.startswith(KEYS)}
    base.update(preset)
    want = ours(shell_env(src, base))
    got = ours(mpienv.env(base))
    assert got == want
    assert got["OMPI_MCA_rmaps_base_oversubscribe"] == "1"
    assert ("OMPI_ALLOW_RUN_AS_ROOT" in got) == (os.getuid() == 0)
    assert mpienv.env(base) is not base and "OMPI_MCA_btl_vader_single_copy_mechanism" not in base


def test_one_definition(src, sources):
    # the five copies of env() that the tools had are gone: every tool takes this one
    hits = [os.path.relpath(p, src) for p, text in sources("tools") if "\ndef env(" in text]
    assert hits == ["tools/pardem_tools/mpienv.py"], hits
