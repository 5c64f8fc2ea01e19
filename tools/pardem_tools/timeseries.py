"""A run's ``timeseries.h5`` (docs/output-files.md) as numpy arrays, with the job's parameters.

    ts = TimeSeries("run/quick")            # a run directory or the .h5 file itself
    ts["s_dev"][ts.loading]                 # rows of the loading half-cycle (deform, tau <= 0.5)
    ts.mu, ts.period, ts.v_max, ts.particles
    ts.polar_at(0.5).density                # the polar group nearest to tau = 0.5
    ts.stress_controlled, ts.servo_phases() # rows and phases of the stress servo
    ts.q_over_p(), ts.strain_vol()          # q / p and 1 - V/V0 (older files: computed)
    ts.frame(), ts.polar_frame()            # the same as pandas DataFrames (if pandas is installed)

Every dataset is read into memory once (the files are small: one row per output step). This is
the one reader of the time series: the tools read timeseries.h5 only through it.
"""
import glob
import os
import tomllib
from dataclasses import dataclass

import h5py
import numpy as np


@dataclass
class PolarGroup:
    """One ``/polar/NNN`` group: 18 bins in theta = arccos(n_z) at one tau."""
    name: str
    tau: float
    step: int
    t: float
    phase: int
    theta: np.ndarray
    count: np.ndarray
    density: np.ndarray
    mean_fn: np.ndarray
    mean_mobilization: np.ndarray


def _text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def _pandas():
    try:
        import pandas
    except ImportError:
        raise ImportError("TimeSeries.frame() needs pandas, which is not installed (pip install pandas, or "
                          "Debian's python3-pandas); the numpy arrays are ts[name]") from None
    return pandas


def timeseries_path(run):
    """The time-series file of a run directory (or the file itself)."""
    return os.path.join(run, "timeseries.h5") if os.path.isdir(run) else run


class TimeSeries:
    """Datasets (``ts[name]``), file attributes, the parsed job and row selections of one run."""

    def __init__(self, run):
        self.path = timeseries_path(run)
        self.run_dir = os.path.dirname(os.path.abspath(self.path))
        with h5py.File(self.path, "r") as f:
            self.data = {k: f[k][()] for k in f if isinstance(f[k], h5py.Dataset)}
            self.attrs = {k: f.attrs[k] for k in f.attrs}
            self.polar = [self._polar_group(name, f["polar"][name]) for name in f["polar"]] if "polar" in f else []
        self.polar.sort(key=lambda g: (g.step, g.tau))
        self.job_text = _text(self.attrs.get("job_text", ""))
        self.job = tomllib.loads(self.job_text) if self.job_text else {}
        self.dt = float(self.attrs["dt"]) if "dt" in self.attrs else float("nan")

    @staticmethod
    def _polar_group(name, g):
        a = g.attrs
        return PolarGroup(name, float(a["tau"]), int(a["step"]), float(a.get("t", np.nan)), int(a.get("phase", -1)),
                          g["theta"][()], g["count"][()].astype(np.int64), g["density"][()], g["mean_fn"][()],
                          g["mean_mobilization"][()])

    # --- datasets -------------------------------------------------------------------------
    def __getitem__(self, key):
        return self.data[key]

    def __contains__(self, key):
        return key in self.data

    def __len__(self):
        return len(self.data["step"])

    # --- pandas (optional) ----------------------------------------------------------------
    def frame(self):
        """The datasets as a pandas DataFrame, one row per output step: a column per 1-D dataset,
        vectors as name_x, name_y, name_z and 3 x 3 tensors as name_xx, name_xy, ... name_zz."""
        pd = _pandas()
        cols = {}
        for k, v in self.data.items():
            if v.ndim == 1:
                cols[k] = v
            elif v.ndim == 2 and v.shape[1] == 3:
                cols.update(("%s_%s" % (k, a), v[:, i]) for i, a in enumerate("xyz"))
            elif v.ndim == 3 and v.shape[1:] == (3, 3):
                cols.update(("%s_%s%s" % (k, a, b), v[:, i, j]) for i, a in enumerate("xyz") for j, b in enumerate("xyz"))
        return pd.DataFrame(cols)

    def polar_frame(self):
        """The polar groups as a pandas DataFrame, one row per group and bin (group, tau, step, t,
        phase, bin, theta, count, density, mean_fn, mean_mobilization)."""
        pd = _pandas()
        rows = [(g.name, g.tau, g.step, g.t, g.phase, b, g.theta[b], g.count[b], g.density[b], g.mean_fn[b],
                 g.mean_mobilization[b]) for g in self.polar for b in range(len(g.theta))]
        return pd.DataFrame(rows, columns=["group", "tau", "step", "t", "phase", "bin", "theta", "count", "density",
                                           "mean_fn", "mean_mobilization"])

    # --- job parameters -------------------------------------------------------------------
    # The file's job_text is the job file as read, without the command line's --set overrides
    # (pardem-mpi does not record them), so the parameters that the data determine are taken
    # from the data; a disagreement with job_text is recorded in ``notes``.
    @property
    def phases(self):
        """The job's [[phase]] tables, in order (the ``phase`` dataset indexes this list)."""
        return self.job.get("phase", [])

    def _deform_phase(self):
        for p in self.phases:
            if p.get("kind") == "deform":
                return p
        return {}

    def _note(self, msg):
        if msg not in self.notes:
            self.notes.append(msg)

    @property
    def notes(self):
        if not hasattr(self, "_notes"):
            self._notes = []
        return self._notes

    @property
    def mu(self):
        """Friction coefficient: a snapshot's ``mu`` attribute (the value the run used) if the run
        has snapshots, else the job's, checked against the data: with mu = 0 the engine has no
        tangential springs (e_elastic_t = 0 on every row), with mu > 0 they are non-zero."""
        if hasattr(self, "_mu"):
            return self._mu
        job_mu = float(self.job.get("contact", {}).get("mu", 0.0))
        mu = job_mu
        snaps = sorted(glob.glob(os.path.join(self.run_dir, "snapshots", "snapshot-*.h5")))
        if snaps:
            with h5py.File(snaps[0], "r") as f:
                mu = float(f.attrs["mu"])
        elif "e_elastic_t" in self.data and np.any(self.data["contacts"] > 0):
            springs = bool(np.any(self.data["e_elastic_t"] > 0))
            if job_mu > 0 and not springs:
                mu = 0.0
            elif job_mu == 0 and springs:
                mu = float("nan")
        if not (mu == job_mu):
            self._note("job_text says contact.mu = %g, the run used %g (a --set override?)" % (job_mu, mu))
        self._mu = mu
        return mu

    @property
    def period(self):
        """T of the first deform phase, measured as dt/dtau between its first and next-to-last
        rows (the last row's tau is clamped to tau_end while its t is not); the job's value when
        the phase has fewer than three rows; None without a deform phase."""
        job_t = self._deform_phase().get("period")
        idx = [i for i, p in enumerate(self.phases) if p.get("kind") == "deform"]
        rows = np.flatnonzero((self.data["phase"] == idx[0]) & self.deform) if idx else np.array([], int)
        if rows.size < 3:
            return float(job_t) if job_t is not None else None
        t, tau = self.data["t"][rows], self.data["tau"][rows]
        T = float((t[-2] - t[0]) / (tau[-2] - tau[0]))
        if job_t is not None and abs(T - float(job_t)) > 1e-6 * T:
            self._note("job_text says period = %g, the rows say %.6g (a --set override?)" % (float(job_t), T))
        return T

    @property
    def v_max(self):
        """volume_fraction_max of the (first) deform phase as the job text says (None if it uses
        strain_amplitude); the measured maximum is ``self["volume_fraction"][self.deform].max()``."""
        v = self._deform_phase().get("volume_fraction_max")
        return float(v) if v is not None else None

    @property
    def particles(self):
        """N = 2 contacts / C from a row with contacts (C = 2 M / N exactly), else particles.count."""
        n = self.job.get("particles", {}).get("count")
        c, z = self.data["contacts"], self.data["coordination"]
        ok = np.flatnonzero(z > 0)
        if ok.size:
            measured = int(round(2.0 * c[ok[-1]] / z[ok[-1]]))
            if n is not None and int(n) != measured:
                self._note("job_text says particles.count = %d, the rows say N = %d (a --set override?)"
                           % (int(n), measured))
            return measured
        return int(n) if n is not None else None

    @property
    def label(self):
        return "mu = %g" % self.mu

    # --- row selections -------------------------------------------------------------------
    @property
    def deform(self):
        """Rows of deform phases (finite tau)."""
        return np.isfinite(self.data["tau"])

    @property
    def loading(self):
        """Deform rows with tau <= 0.5 (v0 -> v_max)."""
        tau = self.data["tau"]
        return self.deform & (np.nan_to_num(tau, nan=2.0) <= 0.5)

    @property
    def unloading(self):
        """Deform rows with tau >= 0.5 (includes the turning point, so curves join)."""
        tau = self.data["tau"]
        return self.deform & (np.nan_to_num(tau, nan=-1.0) >= 0.5)

    @property
    def stress_controlled(self):
        """Rows where the stress servo moves at least one axis (``control`` = 1 on some axis;
        docs/output-files.md). None in a file written before the servo (no ``control`` dataset)."""
        if "control" not in self.data:
            return np.zeros(len(self), dtype=bool)
        return np.any(self.data["control"] == 1, axis=1)

    def servo_phases(self, deviatoric=False):
        """Indices of the phases with stress-controlled rows, in order. ``deviatoric``: only those
        that also prescribe the strain of an axis (triaxial, mixed with a strain or a held axis),
        leaving out the all-stress phases (an isotropic compression to a pressure)."""
        rows = self.stress_controlled
        if deviatoric:
            rows = rows & np.any(self.data["control"] == 0, axis=1)
        return [int(k) for k in np.unique(self.data["phase"][rows])]

    def q_over_p(self, axis=2):
        """q / p with ``axis`` (0, 1, 2) as the axial direction, q = sigma_aa - (the other two)/2
        of ``stress``: the ``q_over_p`` column for z when the file has it, else from ``stress``
        and ``pressure``."""
        if axis == 2 and "q_over_p" in self.data:
            return self.data["q_over_p"]
        s = self.data["stress"]
        diag = np.stack([s[:, a, a] for a in range(3)], axis=1)
        q = diag[:, axis] - 0.5 * (diag.sum(axis=1) - diag[:, axis])
        with np.errstate(divide="ignore", invalid="ignore"):
            return q / self.data["pressure"]

    def strain_vol(self):
        """Volumetric strain 1 - V/V0, compression positive (V0: the strain reference box): the
        ``strain_vol`` column, or 1 - prod(1 - strain) in a file written before it."""
        if "strain_vol" in self.data:
            return self.data["strain_vol"]
        return 1.0 - np.prod(1.0 - self.data["strain"], axis=1)

    def phase_rows(self, kind):
        """Rows of phases of the given kind ("gas", "isotropic", "relax", "deform", "triaxial", ...)."""
        idx = [i for i, p in enumerate(self.phases) if p.get("kind") == kind]
        return np.isin(self.data["phase"], idx)

    def last_phase_rows(self, kind):
        """Rows of the last phase of the given kind (e.g. an isotropic compression branch)."""
        idx = [i for i, p in enumerate(self.phases) if p.get("kind") == kind]
        return self.data["phase"] == idx[-1] if idx else np.zeros(len(self), dtype=bool)

    def row_for_step(self, step):
        """Index of the row written at ``step``, or None."""
        hit = np.flatnonzero(self.data["step"] == int(step))
        return int(hit[-1]) if hit.size else None

    def row_at_tau(self, tau):
        """Index of the deform row nearest to ``tau`` (None without deform rows)."""
        rows = np.flatnonzero(self.deform)
        if rows.size == 0:
            return None
        return int(rows[np.argmin(np.abs(self.data["tau"][rows] - tau))])

    def polar_for_step(self, step):
        hits = [g for g in self.polar if g.step == int(step)]
        return hits[-1] if hits else None

    def polar_at(self, tau, tolerance=0.02):
        """The polar group nearest to ``tau`` (None if none is within ``tolerance``)."""
        if not self.polar:
            return None
        g = min(self.polar, key=lambda g: abs(g.tau - tau))
        return g if abs(g.tau - tau) <= tolerance else None
