"""The jamming point of a frictionless packing by energy minimisation (docs/jamming.md).

Protocol (O'Hern, Silbert, Liu & Nagel, PRE 68, 011306 (2003), section II): a random state
(jobs/jamming/prepare.toml: random non-overlapping insertion at v = 0.3, scaled affinely to
v = 0.60 and minimised: unjammed) is compressed in affine steps of `--step` (0.01), each followed
by an energy minimisation (a pardem-mpi run of jobs/jamming/step.toml from the previous state).
The first jammed state brackets phi_J with the last unjammed one; bisection, always from the
unjammed end of the bracket, halves it down to `--resolution`. Then the jammed state is
compressed further to phi_J + dphi for dphi = 1e-4 ... 1e-1 and minimised to force balance
(max|F|/<f_n> < 1e-10): p(phi), C(phi) and C*(phi).

Jammed or not (jamming_decide.py; decided by a minimisation that ended: converged or unjammed; one
that reaches its iteration cap continues from its own state, up to --continuations times, or
--near-continuations times for a bisection step that halves a bracket at most --near-end
resolutions wide, where the minimisations near phi_J are slowest; one still capped after that is
decided by isostaticity, C* < Z_iso(N') = 6 (1 - 1/N') + 2/N' is unjammed): the minimised energy
per particle E/N above 1e-16 kn <r>^2 means jammed (O'Hern's threshold, V/N > 1e-16 in units of
the spring energy: overlaps delta/<r> ~ 1e-8, far below the phi resolution of the bisection;
above jamming E/N ~ kn <r>^2 (phi - phi_J)^2 stays finite, below it the energy relaxes to zero:
the bisection's minimisations stop as `unjammed` once E/N is below a tenth of the threshold, the
minimiser's energy_floor).

Decompression (`decompress`, cheaper at N = 9261): the jammed packing of the paper job's
frictionless preparation (jobs/prepared/prepare.toml with the seed: dynamic compression to
v = 0.66 and minimisation to max|F|/<f_n> < 1e-10, the same packing the mu0 ensemble series
starts its cycle from) is decompressed in affine steps, each minimised from the previous jammed
state to max|F|/<f_n> < `--bisect-tolerance`, until a step unjams; bisection from the jammed end
of that bracket down to `--resolution`. phi_J is the bracket's centre; the jammed points give
p(phi) and C*(phi) over phi - phi_J = 1e-3 ... 2e-2 and a second estimate of phi_J, the zero of
a straight-line fit of p(phi) over the points within `--fit-range` of the last jammed one. Each
minimisation starts from a nearby minimum, so this needs far fewer force evaluations than the
compression from below; it is a different path, and phi_J depends on the path (Chaudhuri,
Berthier & Sastry 2010), so the two protocols are reported apart.

C* is the coordination of the non-rattlers: particles with fewer than 4 contacts (d + 1 in three
dimensions, the least a frictionless particle needs to be stable) are removed with their
contacts, repeatedly, until none is left; C* = 2 contacts / particles of what remains.
"""
import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np

from . import paths
from .jamming_decide import E_JAMMED, decide
from .jamming_fits import fit_power, linear_zero  # noqa: F401  (fit_power: tests and callers find it here too)
from .jamming_report import report
from .mpienv import env
from .runs import resume_args
from .timeseries import TimeSeries

DPHI_ABOVE = [1e-4, 1e-3, 1e-2, 1e-1]
# What jamming.json keeps of each minimised state.
RECORD_KEYS = ("volume_fraction", "pressure", "coordination", "c_star", "rattlers", "energy", "per_particle", "stop",
               "residual", "evaluations_total", "iterations", "wall_seconds", "jammed", "decided", "decision", "z_iso",
               "contacts", "dphi")


def recorded(state):
    return {k: state[k] for k in RECORD_KEYS if k in state}


def rattler_free(pairs, n):
    """Coordination without rattlers: pairs (M, 2) of particle indices in [0, n)."""
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    alive = np.ones(n, dtype=bool)
    while True:
        keep = alive[pairs[:, 0]] & alive[pairs[:, 1]]
        pairs = pairs[keep]
        z = np.bincount(pairs.ravel(), minlength=n)
        drop = alive & (z < 4)
        if not drop.any():
            break
        alive &= ~drop
    m = int(alive.sum())
    return (2.0 * len(pairs) / m if m else 0.0), n - m


def state_of(out_dir, phase="min"):
    """The minimised state of a step's output directory: JSON summary, time-series row, C*."""
    import h5py
    with open(os.path.join(out_dir, "minimize-%s.json" % phase)) as f:
        s = json.load(f)
    ts = TimeSeries(out_dir)
    for k in ("pressure", "coordination", "volume_fraction", "contacts", "e_elastic"):
        s[k] = float(ts[k][-1])
    with h5py.File(os.path.join(out_dir, "checkpoint-%s.h5" % phase), "r") as cp:
        ids = cp["particles/id"][()]
        r = cp["particles/radius"][()]
        pairs = cp["contacts/pair"][()] if "contacts/pair" in cp else np.zeros((0, 2))
        state = cp["contacts/state"][()] if "contacts/state" in cp else np.zeros(0)
    pairs = pairs[(state & 1) != 0] if len(state) else pairs
    index = np.full(int(ids.max()) + 1, -1, dtype=np.int64)
    index[ids] = np.arange(len(ids))
    s["n"] = int(len(ids))
    s["r_mean"] = float(r.mean())
    s["c_star"], s["rattlers"] = rattler_free(index[pairs.astype(np.int64)], len(ids))
    s["dir"] = out_dir
    return s


class Protocol:
    def __init__(self, a, root):
        self.a = a
        self.root = root  # the checkout: job files, and where the runs start
        self.out = os.path.abspath(a.out)
        self.log = []
        self.kn = 1.0e5

    def run(self, job, out, sets):
        cmd = ["nice", "-n", str(self.a.nice), "mpirun", "-np", str(self.a.ranks), self.a.binary, job,
               "--output", out]
        for s in sets:
            cmd += ["--set", s]
        resumed = resume_args(out)  # a run interrupted earlier (a stopped session) continues from its checkpoint
        if resumed:
            print("  resuming %s from %s" % (os.path.basename(out), os.path.basename(resumed[1])), flush=True)
        cmd += resumed
        os.makedirs(out, exist_ok=True)
        t0 = time.time()
        with open(out + ".log", "a") as log:
            r = subprocess.run(cmd, cwd=self.root, env=env(), stdout=log, stderr=subprocess.STDOUT)
        if r.returncode != 0:
            sys.exit("pardem-mpi failed (%d): %s (log %s.log)" % (r.returncode, " ".join(cmd), out))
        return time.time() - t0

    def minimise(self, start, phi, tol, out, floor):
        if not os.path.exists(os.path.join(out, "minimize-min.json")):
            return self.run(os.path.join(self.root, "jobs/jamming/step.toml"), out,
                            ["particles.start_from=\"%s\"" % start, "phase.min.volume_fraction=%.10f" % phi,
                             "phase.min.force_tolerance=%g" % tol, "phase.min.solver=\"%s\"" % self.a.solver,
                             "phase.min.energy_floor=%g" % floor,
                             "phase.min.max_iterations=%d" % self.a.max_iterations])
        return 0.0

    def step(self, start, phi, tol, tag, floor=1e-20, continuations=None):
        """Minimised state at phi from `start`; a minimisation that reaches its iteration cap
        continues from its own state (up to `continuations` times, default --continuations): jammed
        or not is decided by a minimisation that ended (converged or unjammed), or, still capped, by
        isostaticity (jamming_decide.decide)."""
        base = os.path.join(self.out, "%s-%.7f" % (tag, phi))
        out, wall, evaluations = base, 0.0, 0
        for k in range((self.a.continuations if continuations is None else continuations) + 1):
            wall += self.minimise(start, phi, tol, out, floor)
            s = state_of(out)
            evaluations += s["evaluations"]
            if s["stop"] != "max_iterations":
                break
            start, out = os.path.join(out, "checkpoint-min.h5"), base + "-c%d" % (k + 1)
        s["evaluations_total"] = evaluations
        s["per_particle"] = s["energy"] / s["n"] / (self.kn * s["r_mean"] ** 2)
        decide(s, s["n"])
        s["checkpoint"] = os.path.join(out, "checkpoint-min.h5")
        s["run_seconds"] = wall
        print("  phi = %.7f  %-9s E/N = %.3g kn r^2  p = %.4g  C = %.3f  C* = %.3f  (%s, %d evaluations, %.0f s)%s" %
              (phi, "jammed" if s["jammed"] else "unjammed", s["per_particle"], s["pressure"], s["coordination"],
               s["c_star"], s["stop"], evaluations, wall, self.capped_note(s)),
              flush=True)
        self.log.append(s)
        return s

    @staticmethod
    def capped_note(s):
        if s["decision"] == "isostaticity":
            return "  capped: C* < Z_iso = %.5f, unjammed by isostaticity" % s["z_iso"]
        return "" if s["decided"] else "  UNDECIDED (capped, C* >= Z_iso = %.5f): counted by its energy" % s["z_iso"]

    PREPARE_JOB, PREPARED = "jobs/jamming/prepare.toml", "checkpoint-start.h5"  # the starting state

    def prepare(self):
        out = os.path.join(self.out, "prepare")
        ck = os.path.join(out, self.PREPARED)
        if not os.path.exists(ck):
            self.run(os.path.join(self.root, self.PREPARE_JOB), out,
                     ["particles.seed=%d" % self.a.seed, "particles.count=%d" % self.a.count])
        return ck

    def bisect(self, lo, hi, start_from_jammed):
        """Halve the bracket (lo unjammed, hi jammed) down to --resolution; each step starts from
        the bracket's unjammed end (compression) or its jammed end (decompression). Near the end
        (a bracket at most --near-end resolutions wide) a step may continue --near-continuations
        times: there the minimisations are slowest (seed 2020 at N = 9261 was still capped after 4
        runs of 50000 iterations)."""
        while hi["volume_fraction"] - lo["volume_fraction"] > self.a.resolution:
            near = hi["volume_fraction"] - lo["volume_fraction"] <= self.a.near_end * self.a.resolution
            mid = 0.5 * (hi["volume_fraction"] + lo["volume_fraction"])
            if start_from_jammed:
                mid = round(mid, 10)
            start = (hi if start_from_jammed else lo)["checkpoint"]
            s = self.step(start, mid, self.a.bisect_tolerance, "bisect", E_JAMMED / 10,
                          self.a.near_continuations if near else None)
            if s["jammed"]:
                hi = s
            else:
                lo = s
        return lo, hi

    def main(self):
        a = self.a
        print("seed %d: %s" % (a.seed, self.out), flush=True)
        lo = {"checkpoint": self.prepare(), "volume_fraction": a.start}
        hi = None
        phi = a.start
        while hi is None:
            phi = round(phi + a.step, 10)
            s = self.step(lo["checkpoint"], phi, a.bisect_tolerance, "sweep", E_JAMMED / 10)
            if s["jammed"]:
                hi = s
            else:
                lo = s
        lo, hi = self.bisect(lo, hi, start_from_jammed=False)
        phi_j = 0.5 * (hi["volume_fraction"] + lo["volume_fraction"])
        half = 0.5 * (hi["volume_fraction"] - lo["volume_fraction"])
        print("seed %d: phi_J = %.6f +- %.1e" % (a.seed, phi_j, half), flush=True)
        above = []
        start = hi["checkpoint"]
        for d in (a.dphi or DPHI_ABOVE[:a.above]):
            if phi_j + d <= hi["volume_fraction"]:  # (closer than the bracket: not resolved, and not a compression)
                print("  phi_J + %g is inside the bracket: skipped" % d, flush=True)
                continue
            s = self.step(start, phi_j + d, a.force_tolerance, "above")
            s["dphi"] = d
            above.append(s)
            start = s["checkpoint"]
        rec = {"seed": a.seed, "count": a.count, "polydispersity": 1.5, "solver": a.solver, "phi_J": phi_j,
               "phi_J_half_bracket": half, "unjammed_below": lo["volume_fraction"],
               "jammed_above": hi["volume_fraction"], "energy_threshold_per_particle": E_JAMMED,
               "steps": [recorded(s) for s in self.log],
               "above": [recorded(s) for s in above]}
        with open(os.path.join(self.out, "jamming.json"), "w") as f:
            json.dump(rec, f, indent=1)
        return rec

DECOMPRESS_PHI = [0.655, 0.65, 0.6475, 0.645, 0.6435, 0.642, 0.6405, 0.639, 0.6375, 0.636, 0.6345, 0.633, 0.63]


class Decompression(Protocol):
    """The decompression protocol of the module docstring, for one seed."""

    PREPARE_JOB, PREPARED = "jobs/prepared/prepare.toml", "checkpoint-minimize.h5"  # the paper job's packing

    def prepare(self):
        return os.path.abspath(self.a.start_from) if self.a.start_from else super().prepare()

    def main(self):
        a = self.a
        print("seed %d (decompression): %s" % (a.seed, self.out), flush=True)
        t0 = time.time()
        start = self.prepare()
        hi = lo = None
        for phi in a.phi:
            s = self.step(start, phi, a.bisect_tolerance, "down", E_JAMMED / 10)
            if not s["jammed"]:
                lo = s
                break
            hi, start = s, s["checkpoint"]
        if hi is None or lo is None:
            sys.exit("decompression: no bracket (the first step unjammed, or every step of --phi jammed)")
        lo, hi = self.bisect(lo, hi, start_from_jammed=True)
        phi_j = 0.5 * (hi["volume_fraction"] + lo["volume_fraction"])
        half = 0.5 * (hi["volume_fraction"] - lo["volume_fraction"])
        jammed = sorted((s for s in self.log if s["jammed"] and s["stop"] == "converged"),
                        key=lambda s: s["volume_fraction"])
        for s in jammed:
            s["dphi"] = s["volume_fraction"] - phi_j
        extrap = linear_zero([s for s in jammed if s["volume_fraction"] <= hi["volume_fraction"] + a.fit_range])
        print("seed %d: phi_J = %.6f +- %.1e (bracket)%s; %.0f s" % (
            a.seed, phi_j, half, "" if extrap is None else ", linear p(phi) -> %.6f +- %.1e (%d points)" % (
                extrap["phi_J"], extrap["se"], extrap["points"]), time.time() - t0), flush=True)
        rec = {"seed": a.seed, "count": a.count, "polydispersity": 1.5, "solver": a.solver,
               "protocol": "decompression", "start": start, "phi_J": phi_j, "phi_J_half_bracket": half,
               "unjammed_below": lo["volume_fraction"], "jammed_above": hi["volume_fraction"],
               "phi_J_linear_p": extrap, "fit_range": a.fit_range, "energy_threshold_per_particle": E_JAMMED,
               "wall_seconds": time.time() - t0,
               "steps": [recorded(s) for s in self.log],
               "above": [recorded(s) for s in jammed]}
        with open(os.path.join(self.out, "jamming.json"), "w") as f:
            json.dump(rec, f, indent=1)
        return rec


def near_options(p):
    p.add_argument("--near-end", type=float, default=4.0,
                   help="a bisection step halving a bracket at most this many --resolution wide is near the end")
    p.add_argument("--near-continuations", type=int, default=7,
                   help="runs after one that reached its cap, near the bracket's end (then: isostaticity decides)")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="the protocol for one seed")
    r.add_argument("--seed", type=int, default=2013)
    r.add_argument("--count", type=int, default=9261)
    r.add_argument("--out", default=None, help="output directory (default run/jamming/seed-SEED)")
    r.add_argument("--start", type=float, default=0.60, help="volume fraction of jobs/jamming/prepare.toml")
    r.add_argument("--step", type=float, default=0.01)
    r.add_argument("--resolution", type=float, default=2e-5, help="bracket width at which bisection stops")
    r.add_argument("--solver", default="lmvm")
    r.add_argument("--max-iterations", type=int, default=50000, help="per minimisation run")
    r.add_argument("--continuations", type=int, default=3, help="runs after one that reached its cap")
    near_options(r)
    r.add_argument("--bisect-tolerance", type=float, default=1e-6)
    r.add_argument("--force-tolerance", type=float, default=1e-10, help="above jamming")
    r.add_argument("--above", type=int, default=len(DPHI_ABOVE), help="how many of the points above phi_J")
    r.add_argument("--dphi", type=float, nargs="+", default=None, help="the points above phi_J (default %s)" %
                   DPHI_ABOVE)
    r.add_argument("--ranks", type=int, default=1)
    r.add_argument("--nice", type=int, default=10)
    r.add_argument("--binary", default=None)
    d = sub.add_parser("decompress", help="the decompression protocol for one seed (from the paper job's preparation)")
    d.add_argument("--seed", type=int, default=2013)
    d.add_argument("--count", type=int, default=9261)
    d.add_argument("--out", default=None, help="output directory (default run/jamming/decompress-seed-SEED)")
    d.add_argument("--start-from", default=None,
                   help="a minimised jammed checkpoint to start from (default: run jobs/prepared/prepare.toml)")
    d.add_argument("--phi", type=float, nargs="+", default=DECOMPRESS_PHI, help="the decompression steps")
    d.add_argument("--resolution", type=float, default=2e-4, help="bracket width at which bisection stops")
    d.add_argument("--fit-range", type=float, default=0.0065,
                   help="p(phi) is fitted over the jammed points up to this above the last jammed one")
    d.add_argument("--solver", default="lmvm")
    d.add_argument("--max-iterations", type=int, default=50000, help="per minimisation run")
    d.add_argument("--continuations", type=int, default=3, help="runs after one that reached its cap")
    near_options(d)
    d.add_argument("--bisect-tolerance", type=float, default=1e-6)
    d.add_argument("--ranks", type=int, default=1)
    d.add_argument("--nice", type=int, default=10)
    d.add_argument("--binary", default=None)
    q = sub.add_parser("report", help="phi_J over seeds and the fits")
    q.add_argument("dirs", nargs="*", help="run folders (or their jamming.json)")
    q.add_argument("--from-json", action="append", default=[],
                   help="the records of an earlier report's .json (the committed results), re-reported")
    q.add_argument("-o", "--output", default=None)
    a = ap.parse_args(argv)
    if a.cmd == "report":
        report(a.dirs, a.output, a.from_json)
        return 0
    root = paths.checkout("pardem-jamming")  # job files; defaults of --out and --binary
    a.binary = a.binary or os.path.join(root, "build/bin/pardem-mpi")
    if a.cmd == "run":
        a.out = a.out or os.path.join(root, "run/jamming/seed-%d" % a.seed)
        Protocol(a, root).main()
    else:
        a.out = a.out or os.path.join(root, "run/jamming/decompress-seed-%d" % a.seed)
        Decompression(a, root).main()
    return 0


if __name__ == "__main__":
    sys.exit(main())
