"""Recompute the engine's global quantities from a snapshot, in parallel, and compare.

From the contacts (branch d, f_n, f_t) and particles (radius, mass, velocity) of a
snapshot: stress (contact + kinetic), p, sigma_dev, S_dev, fabric, F_dev, coordination numbers,
mean f_n, the four contact fractions and the polar distributions, with the definitions and the
floating-point operation order of src/analysis/global_quantities.cpp:

    n = d * (1 / r), r = sqrt((dx dx + dy dy) + dz dz);  f = f_n n + f_t (force on a)
    sigma = (1/V) [sum_c f (x) d + sum_p m v (x) v];     F = (1/V) sum_c (V_a + V_b) n (x) n
    weak: f_n < <f_n>; sliding: |f_t| >= (1 - eps) mu max(f_n, 0) from the stored forces, never
    the stored flag (sliding.py; eps = --sliding-eps, 1e-9; every contact for mu = 0); rattlers:
    < 4 (mu = 0) or < 2 contacts; polar: polar.py.

The engine classifies by its Coulomb flag, so comparing the classes with the time series tests the
flag against the forces; the JSON also has, per snapshot, the flag against the force criterion for
eps = 1e-9 ... 1e-2 (``sliding_check``).

Parallel: the ranks of an mpi4py communicator share the contact rows (and particle rows) of a
snapshot; every sum is exact (exact.py) and integer counts are exact, so 1 and K ranks give the
same bits. Comparing with the time-series row of the snapshot's step therefore tests both the
engine's analysis and the snapshot's contents.

CLI (tools/pardem-recompute): ``mpirun -np K tools/pardem-recompute RUN_DIR [--snapshot FILE ...]``.
"""
import argparse
import json
import math
import sys

import numpy as np

from . import exact, invariants, polar, sliding as sliding_mod
from .snapshot import list_snapshots, read_snapshot
from .timeseries import TimeSeries

FOUR_THIRDS_PI = 4.0 / 3.0 * math.pi    # evaluated as the engine's 4.0 / 3.0 * kPi
SCALARS = ("pressure", "stress_dev", "s_dev", "s_dev_signed", "f_dev", "f_dev_signed", "contacts",
           "rattlers", "coordination", "coordination_nonrattler", "mean_fn", "volume_fraction",
           "phi_wsl", "phi_ssl", "phi_wst", "phi_sst")
TENSORS = ("stress", "stress_kinetic", "fabric")
POLAR = ("count", "density", "mean_fn", "mean_mobilization")


def sphere_volume(a):
    """4/3 pi a^3 in the engine's order ((4/3 pi) a) a) a."""
    return FOUR_THIRDS_PI * a * a * a


def _allreduce_ints(comm, array):
    if comm is None or comm.size == 1:
        return array
    from mpi4py import MPI
    out = np.empty_like(array)
    comm.Allreduce(array, out, op=MPI.SUM)
    return out


def recompute(snap, comm=None, sliding_eps=sliding_mod.DEFAULT_EPS):
    """Global quantities of a snapshot (see module doc): a dict with the time series' names for
    scalars and tensors, and ``polar`` (a dict of count, density, mean_fn, mean_mobilization).
    Collective over ``comm`` when given (every rank gets the same result). Sliding contacts are
    those at the Coulomb limit within ``sliding_eps`` (sliding.py), from the forces alone."""
    friction = snap.mu > 0.0
    d, fn, ft = snap.branch, snap.force_normal, snap.force_tangential
    dx, dy, dz = d[:, 0], d[:, 1], d[:, 2]
    r = np.sqrt((dx * dx + dy * dy) + dz * dz)
    n = d * (1.0 / r)[:, None]
    f = fn[:, None] * n + ft
    vsum = sphere_volume(snap.radius[snap.pair[:, 0]]) + sphere_volume(snap.radius[snap.pair[:, 1]])
    terms = [f[:, a] * d[:, b] for a in range(3) for b in range(3)]          # stress, row-major
    terms += [(vsum * n[:, a]) * n[:, b] for a in range(3) for b in range(3)]  # fabric
    terms.append(fn)
    m, v = snap.mass, snap.velocity
    pterms = [(m * v[:, a]) * v[:, b] for a in range(3) for b in range(3)]    # kinetic stress
    p0, p1 = snap.particle_rows
    pterms.append(sphere_volume(snap.radius[p0:p1]))

    # Polar sums: every contact in bins b and 17 - b (n and -n).
    bins = polar.both_bins(n[:, 2]) if len(fn) else np.zeros((0, 2), np.int64)
    if friction:
        tnorm = sliding_mod.tangential_norm(ft)
        mob = np.where(fn > 0, tnorm / (snap.mu * np.where(fn > 0, fn, 1.0)), 0.0)
    else:
        mob = np.zeros_like(fn)
    B = polar.BINS
    pol = exact.fixed_sums(np.repeat(fn, 2), bins.ravel(), B)
    pol += exact.fixed_sums(np.repeat(mob, 2), bins.ravel(), B)

    fixed = exact.column_sums(np.stack(terms, axis=1) if len(fn) else np.zeros((0, 19)))
    fixed += exact.column_sums(np.stack(pterms, axis=1))
    fixed = exact.allreduce(comm, fixed + pol)
    vals = [exact.to_float(x) for x in fixed]
    sc, sf, sum_fn = vals[0:9], vals[9:18], vals[18]
    sk, vol_p = vals[19:28], vals[28]
    pol_fn, pol_mob = vals[29:29 + B], vals[29 + B:29 + 2 * B]

    # Integer reductions: per-particle contact counts, classes (they need the global mean f_n of
    # the first reduction), polar counts.
    z = np.bincount(snap.pair.ravel(), minlength=snap.particles).astype(np.int64)
    M = snap.contacts
    mean_fn = sum_fn / M if M > 0 else 0.0
    strong = ~(fn < mean_fn)
    sliding = sliding_mod.sliding_from_forces(fn, ft, snap.mu, sliding_eps)
    cls = np.array([np.sum(sliding & ~strong), np.sum(sliding & strong),
                    np.sum(~sliding & ~strong), np.sum(~sliding & strong)], dtype=np.int64)
    cnt = np.bincount(bins.ravel(), minlength=B).astype(np.int64)
    ints = _allreduce_ints(comm, np.concatenate([z, cls, cnt, [len(fn)]]))
    N = snap.particles
    z, cls, cnt, total = ints[:N], ints[N:N + 4], ints[N + 4:N + 4 + B], int(ints[-1])
    if total != M:
        raise ValueError("%s: %d contact rows, attribute contacts = %d" % (snap.path, total, M))

    V = (snap.box[0] * snap.box[1]) * snap.box[2]
    out = {"stress_kinetic": np.array(sk).reshape(3, 3) / V}
    out["stress"] = np.array(sc).reshape(3, 3) / V + out["stress_kinetic"]
    out["fabric"] = np.array(sf).reshape(3, 3) / V
    out.update({k: float(x) for k, x in invariants.stress_measures(out["stress"]).items()})
    out.update({k: float(x) for k, x in invariants.fabric_measures(out["fabric"]).items()})
    zmin = 2 if friction else 4
    nonr = z[z >= zmin]
    out.update(contacts=M, rattlers=int(np.sum(z < zmin)), mean_fn=mean_fn, volume_fraction=vol_p / V,
               coordination=2.0 * M / N if N > 0 else 0.0,
               coordination_nonrattler=float(nonr.sum()) / len(nonr) if len(nonr) else 0.0)
    for k, name in enumerate(("phi_wsl", "phi_ssl", "phi_wst", "phi_sst")):
        out[name] = int(cls[k]) / float(M) if M > 0 else 0.0
    safe = np.where(cnt > 0, cnt, 1).astype(np.float64)
    out["polar"] = {"theta": polar.centres(), "count": cnt, "density": polar.density(cnt),
                    "mean_fn": np.where(cnt > 0, np.array(pol_fn) / safe, 0.0),
                    "mean_mobilization": np.where(cnt > 0, np.array(pol_mob) / safe, 0.0)}
    return out


def rel_diff(a, b):
    """max |a - b| / max(|a|, |b|) over the elements (0 if equal, inf if one side is NaN)."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if a.shape != b.shape:
        return math.inf
    nan_a, nan_b = np.isnan(a), np.isnan(b)
    if np.any(nan_a != nan_b):
        return math.inf
    a, b = a[~nan_a], b[~nan_b]
    if a.size == 0 or np.array_equal(a, b):
        return 0.0
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(a)), np.max(np.abs(b))))


def compare(result, ts, row, group=None):
    """Relative differences {name: d} between a recomputation and time-series row ``row``
    (and polar group ``group`` of the same step, if given, as ``polar.<name>``)."""
    diffs = {k: rel_diff(result[k], ts[k][row]) for k in TENSORS + SCALARS if k in ts}
    if group is not None:
        for k in POLAR:
            diffs["polar." + k] = rel_diff(result["polar"][k], getattr(group, k))
    return diffs


def _jsonable(result):
    out = {}
    for k, v in result.items():
        out[k] = _jsonable(v) if isinstance(v, dict) else (np.asarray(v).tolist() if isinstance(v, np.ndarray) else v)
    return out


class OneRank:
    """The communicator of a run without mpi4py (an optional dependency: pip install
    "pardem-tools[mpi]"): one rank, the same results as mpirun -np 1."""
    rank, size = 0, 1

    @staticmethod
    def allgather(value):
        return [value]


def world():
    """MPI.COMM_WORLD, or OneRank() where mpi4py is not installed."""
    try:
        from mpi4py import MPI
    except ImportError:
        return OneRank()
    return MPI.COMM_WORLD


def main(argv=None):
    ap = argparse.ArgumentParser(prog="pardem-recompute", description=(
        "Recompute stress, fabric, coordination, contact fractions and polar distributions from a "
        "run's snapshots (in parallel under mpirun) and compare them with the time series rows of "
        "the same steps. Exit 1 if a relative difference exceeds the tolerance, 2 if nothing could "
        "be compared."))
    ap.add_argument("run_dir")
    ap.add_argument("--snapshot", action="append", default=[], metavar="FILE",
                    help="a snapshot file (repeatable; default: all of RUN_DIR/snapshots)")
    ap.add_argument("--tolerance", type=float, default=1e-10)
    ap.add_argument("--json", metavar="FILE", help="write recomputed values and differences as JSON")
    ap.add_argument("--sliding-eps", type=float, default=sliding_mod.DEFAULT_EPS, metavar="EPS",
                    help="a contact slides if |f_t| >= (1 - EPS) mu f_n (default %(default)g)")
    args = ap.parse_args(argv)
    comm = world()
    root = comm.rank == 0
    say = print if root else (lambda *a, **k: None)

    ts = TimeSeries(args.run_dir)
    files = args.snapshot or list_snapshots(args.run_dir)
    if not files:
        say("pardem-recompute: no snapshots in %s/snapshots (set output.snapshot_every)" % args.run_dir)
        return 2
    records, worst = [], {}
    say("%d snapshot(s), %d rank(s), tolerance %.1e" % (len(files), comm.size, args.tolerance))
    say("%12s %8s %7s %5s  %-10s %s" % ("step", "tau", "M", "polar", "max rel", "worst quantity"))
    for path in files:
        snap = read_snapshot(path, comm)
        res = recompute(snap, comm, args.sliding_eps)
        check = sliding_mod.add_tables(comm.allgather(sliding_mod.flag_table(snap)))
        row = ts.row_for_step(snap.step)
        rec = {"file": path, "step": snap.step, "tau": snap.tau, "contacts": snap.contacts,
               "compared": row is not None, "values": _jsonable(res), "sliding_check": check}
        if row is None:
            say("%12d %8.4f %7d %5s  (no time-series row at this step: not compared)"
                % (snap.step, snap.tau, snap.contacts, "-"))
        else:
            group = ts.polar_for_step(snap.step)
            diffs = compare(res, ts, row, group)
            rec["diffs"] = diffs
            name = max(diffs, key=diffs.get)
            say("%12d %8.4f %7d %5s  %-10.3e %s" % (snap.step, snap.tau, snap.contacts,
                                                    "yes" if group else "-", diffs[name], name))
            for k, d in diffs.items():
                if k not in worst or d > worst[k][0]:
                    worst[k] = (d, snap.step)
        records.append(rec)
    compared = [r for r in records if r["compared"]]
    overall = max((d for d, _ in worst.values()), default=0.0)
    if root and args.json:
        with open(args.json, "w") as f:
            json.dump({"run": args.run_dir, "ranks": comm.size, "tolerance": args.tolerance,
                       "sliding_eps": args.sliding_eps,
                       "max_rel_diff": overall, "snapshots": records}, f, indent=1)
    if len(compared) < len(records):
        say("note: %d snapshot step(s) are not time-series rows. Rows are written every output.every "
            "steps counted from the start of each phase, snapshots every snapshot_every global steps: "
            "they coincide only while every earlier phase had a multiple of output.every steps "
            "(e.g. dt given explicitly and relax phases without early-stop criteria, as "
            "tests/tools/small.toml)." % (len(records) - len(compared)))
    if not compared:
        say("pardem-recompute: no snapshot step is a time-series row: nothing compared")
        return 2
    say("\n%-28s %-10s %s" % ("quantity", "max rel", "at step"))
    for k, (d, step) in worst.items():
        say("%-28s %-10.3e %d" % (k, d, step))
    ok = overall <= args.tolerance
    say("\n%d of %d snapshot(s) compared (%d with polar data); max relative difference %.3e: %s"
        % (len(compared), len(records), sum("polar.count" in r["diffs"] for r in compared), overall,
           "ok" if ok else "ABOVE TOLERANCE %.1e" % args.tolerance))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
