"""The environment mpirun needs here, as tools/mpi-env.sh sets it for the shell (the two are kept
equal by tests/tools/test_mpienv.py):

- as root (containers, CI) Open MPI refuses to run unless told it may;
- more ranks than cores (oversubscription);
- no core binding: each mpirun binds its ranks from core 0 on, knowing nothing of other mpiruns,
  so two 1-rank runs at once (a campaign beside a test) would share core 0 while core 1 idles;
- the shared-memory transport only (one machine; avoids slow TCP/openib probing in containers);
- PARDEM_PYTHON, the interpreter the tests run the tools with.

A value the caller's environment already has is kept, except the oversubscription (as in the
script)."""
import os

DEFAULTS = {
    "OMPI_MCA_hwloc_base_binding_policy": "none",
    "OMPI_MCA_btl": "self,vader",
    "OMPI_MCA_btl_vader_single_copy_mechanism": "none",
    "PARDEM_PYTHON": "/usr/bin/python3",
}


def env(base=None):
    """A copy of ``base`` (default os.environ) with tools/mpi-env.sh's settings."""
    e = dict(os.environ if base is None else base)
    if os.getuid() == 0:
        e.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    e["OMPI_MCA_rmaps_base_oversubscribe"] = "1"
    for k, v in DEFAULTS.items():
        e.setdefault(k, v)
    return e
