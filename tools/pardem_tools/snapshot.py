"""A snapshot ``snapshots/snapshot-<step>.h5`` (docs/checkpoints.md, "Snapshots for viewing").

With an mpi4py communicator each rank reads only its block of the contact rows and of the
particle rows (contiguous blocks, like the engine's ``block_begin``: the first n % size ranks get
one row more); every rank also reads all radii, which the fabric of a contact needs for both
ends. h5py opens the file read-only and serially on each rank; no parallel HDF5 is needed.
"""
import glob
import os
import re
from dataclasses import dataclass

import h5py
import numpy as np


def block_range(n, size, rank):
    """[begin, end) of rank's contiguous block when n rows are split over size ranks."""
    base, extra = divmod(int(n), int(size))
    begin = rank * base + min(rank, extra)
    return begin, begin + base + (1 if rank < extra else 0)


@dataclass
class Snapshot:
    """Attributes of the file, all radii, and this rank's particle and contact blocks."""
    path: str
    step: int
    time: float
    tau: float
    box: np.ndarray          # (3,) lengths
    particles: int           # N (all ranks)
    contacts: int            # M (all ranks)
    mu: float
    kn: float
    kt: float
    radius: np.ndarray       # (N,) every particle: the fabric needs both ends of a contact
    particle_rows: tuple     # [begin, end) of the particle block below
    mass: np.ndarray         # (n,)
    velocity: np.ndarray     # (n, 3)
    contact_rows: tuple      # [begin, end) of the contact block below
    pair: np.ndarray         # (m, 2) ids a < b
    branch: np.ndarray       # (m, 3) x_a - x_b through the periodic image
    force_normal: np.ndarray  # (m,)
    force_tangential: np.ndarray  # (m, 3) on a
    sliding: np.ndarray      # (m,) bool


def read_snapshot(path, comm=None):
    """Read a snapshot; with ``comm`` (mpi4py) only this rank's blocks of particles and contacts."""
    size, rank = (comm.size, comm.rank) if comm is not None else (1, 0)
    with h5py.File(path, "r") as f:
        a = f.attrs
        n, m = int(a["particles"]), int(a["contacts"])
        p0, p1 = block_range(n, size, rank)
        c0, c1 = block_range(m, size, rank)
        c = f["contacts"]
        if m > 0:
            pair = c["pair"][c0:c1].astype(np.int64)
            branch, fn = c["branch"][c0:c1], c["force_normal"][c0:c1]
            ft, sl = c["force_tangential"][c0:c1], c["sliding"][c0:c1].astype(bool)
        else:  # zero-length datasets may have no stored extent: build empty arrays
            pair, branch, fn = np.zeros((0, 2), np.int64), np.zeros((0, 3)), np.zeros(0)
            ft, sl = np.zeros((0, 3)), np.zeros(0, bool)
        return Snapshot(path=path, step=int(a["step"]), time=float(a["time"]), tau=float(a["tau"]),
                        box=np.asarray(a["box"], dtype=np.float64), particles=n, contacts=m,
                        mu=float(a["mu"]), kn=float(a["kn"]), kt=float(a["kt"]),
                        radius=f["radius"][()], particle_rows=(p0, p1),
                        mass=f["mass"][p0:p1], velocity=f["velocity"][p0:p1], contact_rows=(c0, c1),
                        pair=pair, branch=branch, force_normal=fn, force_tangential=ft, sliding=sl)


def list_snapshots(run_dir):
    """Snapshot files of a run directory, sorted by step."""
    files = glob.glob(os.path.join(run_dir, "snapshots", "snapshot-*.h5"))

    def step(p):
        m = re.search(r"snapshot-(\d+)\.h5$", p)
        return int(m.group(1)) if m else -1
    return sorted(files, key=step)
