"""Sliding contacts from the forces of a snapshot, and the engine's flag compared with them.

Definition used by the tools (tools/pardem-recompute, the ensemble tables):

    a contact slides  <=>  |f_t| >= (1 - eps) mu max(f_n, 0)        (eps = 1e-9 by default)

that is, its tangential force is at the Coulomb limit within a relative eps; a contact with
f_n <= 0 (damping stronger than the spring: no friction available) slides. With mu = 0 every
contact slides. This looks only at the stored forces, never at the stored ``sliding`` flag.

The engine's flag (the ``sliding`` column of a snapshot, and the time series' phi_*) is set when
the step's trial force exceeds the limit strictly (contact/linear_spring_dashpot.hpp); such a
contact leaves the step with |f_t| = mu f_n up to rounding (ratio >= 1 - 4e-16 in the fixture
runs). A contact that slid and then stopped just below the limit is not flagged; larger eps count
it as sliding. ``flag_table`` counts both ways for each eps of ``EPS_SCAN``.
"""
import numpy as np

from . import invariants

DEFAULT_EPS = 1e-9
EPS_SCAN = (1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2)


def tangential_norm(ft):
    """|f_t| per contact, summed as the recomputation's mobilization is ((x^2 + y^2) + z^2)."""
    ft = np.asarray(ft, dtype=np.float64)
    return np.sqrt(invariants.eigen_sum([ft[:, 0] * ft[:, 0], ft[:, 1] * ft[:, 1], ft[:, 2] * ft[:, 2]]))


def sliding_from_forces(fn, ft, mu, eps=DEFAULT_EPS):
    """Boolean per contact: at the Coulomb limit within eps (see the module doc)."""
    fn = np.asarray(fn, dtype=np.float64)
    if not mu > 0.0:
        return np.ones(fn.shape, dtype=bool)
    return tangential_norm(ft) >= (1.0 - eps) * (mu * np.maximum(fn, 0.0))


def flag_table(snap, eps_values=EPS_SCAN):
    """Per eps: contacts sliding by the force criterion, and how many of them the flag misses
    (``force_only``) or the flag has beyond them (``flag_only``), for this rank's contact block.
    Integer counts: add them over ranks for the whole snapshot."""
    flag = snap.sliding if snap.mu > 0 else np.ones(len(snap.force_normal), dtype=bool)
    rows = []
    for eps in eps_values:
        s = sliding_from_forces(snap.force_normal, snap.force_tangential, snap.mu, eps)
        rows.append([int(np.sum(s)), int(np.sum(s & ~flag)), int(np.sum(flag & ~s))])
    return {"eps": list(eps_values), "flagged": int(np.sum(flag)), "contacts": int(len(flag)),
            "counts": rows}


def add_tables(tables):
    """Sum the integer counts of flag tables of the ranks' blocks (same eps lists)."""
    out = {"eps": tables[0]["eps"], "flagged": sum(t["flagged"] for t in tables),
           "contacts": sum(t["contacts"] for t in tables)}
    out["counts"] = [[sum(t["counts"][i][j] for t in tables) for j in range(3)] for i in range(len(out["eps"]))]
    return out
