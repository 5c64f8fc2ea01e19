"""Ensemble figures from the records (mean and standard-error band over realizations):

ens_fig1_stress.png   signed axial stress (sigma_zz - (sigma_xx + sigma_yy)/2)/p and S_dev against
                      deviatoric strain, loading solid, unloading dashed
ens_fig2_fabric.png   F_dev (loading) and the signed fabric (F_zz - (F_xx + F_yy)/2)/tr F, both branches
ens_fig3_fractions.png contact classes of mu = 0.1 against tau: window-averaged (0.01 in tau) mean and
                      band, with one realization's instantaneous rows on the grid (thin)
uniaxial-mu0.1-quicklook.png  tools/plot_timeseries.py of the mu = 0.1 run of seed 2013 (the jobs'
                      seed), when its time series is on this machine
"""
import os
import subprocess

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from . import stats  # noqa: E402
from .ensemble import CLASSES, GRID  # noqa: E402

COLORS = {"mu0": "tab:blue", "mu0.01": "tab:orange", "mu0.1": "tab:green"}
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _band(ax, x, recs, key, color, style, label, sel, curves="curves"):
    Y = np.array([r[curves][key] for r in recs.values()], dtype=float)
    m, s, n = stats.mean_sem(Y)
    ax.plot(x[sel], m[sel], style, color=color, label=label)
    if Y.shape[0] >= 2:
        ax.fill_between(x[sel], (m - s)[sel], (m + s)[sel], color=color, alpha=0.25, lw=0)


def ensemble_figures(recs, out, runs_dir):
    os.makedirs(out, exist_ok=True)
    written = []
    main = [(k, recs[k]) for k in ("mu0", "mu0.01", "mu0.1") if recs.get(k)]
    load, unload = GRID <= 0.5, GRID >= 0.5
    if main:
        for name, pairs in (("ens_fig1_stress.png", (("stress_axial", "(s_zz - (s_xx+s_yy)/2) / p"), ("s_dev", "S_dev"))),
                            ("ens_fig2_fabric.png", (("f_dev", "F_dev (loading)"), ("fabric_axial_norm", "(F_zz - (F_xx+F_yy)/2) / tr F")))):
            fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
            for ax, (key, lab) in zip(axes, pairs):
                for series, rs in main:
                    x = 100 * stats.mean_sem(np.array([r["curves"]["strain_dev"] for r in rs.values()], float))[0]
                    _band(ax, x, rs, key, COLORS[series], "-", "%s (n = %d)" % (series, len(rs)), load)
                    if key != "f_dev":
                        _band(ax, x, rs, key, COLORS[series], "--", None, unload)
                ax.axhline(0, color="k", lw=0.5)
                ax.set(xlabel="deviatoric strain [%]", ylabel=lab)
                ax.grid(alpha=0.3)
                ax.legend(fontsize=8)
            fig.suptitle("ensemble mean +- standard error (loading solid, unloading dashed)")
            fig.tight_layout()
            fig.savefig(os.path.join(out, name), dpi=110)
            plt.close(fig)
            written.append(os.path.join(out, name))
    if recs.get("mu0.1"):
        rs = recs["mu0.1"]
        fig, ax = plt.subplots(figsize=(7, 4.5))
        first = rs[min(rs)]
        for key, color in zip(CLASSES, ("tab:blue", "tab:orange", "tab:green", "tab:red")):
            ax.plot(GRID, first["curves"][key], "-", color=color, lw=0.5, alpha=0.6)
            _band(ax, GRID, rs, key, color, "-", key, np.ones(GRID.size, bool), "curves_window")
        ax.set(xlabel="tau", ylabel="fraction of contacts", xlim=(0, 1),
               title="mu = 0.1, n = %d: window mean (0.01 tau) +- s.e.; thin: seed %d rows" % (len(rs), min(rs)))
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "ens_fig3_fractions.png"), dpi=110)
        plt.close(fig)
        written.append(os.path.join(out, "ens_fig3_fractions.png"))
    ts = os.path.join(runs_dir, "mu0.1", "particles.seed=2013", "timeseries.h5")
    if os.path.exists(ts) and 2013 in recs.get("mu0.1", {}):
        q = os.path.join(out, "uniaxial-mu0.1-quicklook.png")
        subprocess.run(["/usr/bin/python3", os.path.join(ROOT, "tools", "plot_timeseries.py"), ts, "-o", q], check=True)
        written.append(q)
    return written
