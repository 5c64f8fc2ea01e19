"""Continuing a pardem-mpi run that was interrupted (a stopped session, a signal): its newest
readable checkpoint, and the arguments that continue it."""
import glob
import os


def newest_checkpoint(out_dir):
    """The checkpoint of the latest step in a run's directory (None if there is none)."""
    import h5py
    best, step = None, -1
    for path in glob.glob(os.path.join(out_dir, "checkpoint-*.h5")):
        try:
            with h5py.File(path, "r") as f:
                s = int(f["state"].attrs["step"])
        except Exception:
            continue  # a damaged file is no place to resume from
        if s > step:
            best, step = path, s
    return best


def resume_args(out_dir):
    """The pardem-mpi arguments that continue an interrupted run in out_dir: --restart from its
    newest readable checkpoint; with none, a start stopped before its first checkpoint has nothing
    to continue, so its run-id and time series go (pardem-mpi refuses a folder with outputs)."""
    ckpt = newest_checkpoint(out_dir)
    if ckpt:
        return ["--restart", ckpt]
    for name in ("run-id", "timeseries.h5"):
        if os.path.exists(os.path.join(out_dir, name)):
            os.remove(os.path.join(out_dir, name))
    return []
