"""Ensemble figures from the records (mean and standard-error band over realizations):

ens_fig1_stress.png   signed axial stress (sigma_zz - (sigma_xx + sigma_yy)/2)/p and S_dev against
                      deviatoric strain, loading solid, unloading dashed
ens_fig2_fabric.png   F_dev (loading) and the signed fabric (F_zz - (F_xx + F_yy)/2)/tr F, both branches
ens_fig3_fractions.png contact classes of mu = 0.1 against tau: window-averaged (0.01 in tau) mean and
                      band, with one realization's instantaneous rows on the grid (thin)
ens_fig4_polar.png    polar distributions at tau = 0, 0.5, 1 (contacts, mean f_n, mean f_t/(mu f_n)),
                      each realization's g/a0 = 1 + a2 P2(cos theta) + a4 P4(cos theta) from its
                      Legendre coefficients, then the mean and standard-error band over realizations
ens_fig1_stress-<set>.png, ens_fig2_fabric-<set>.png, ens_fig4_polar-<set>.png
                      the same for each claim set of the campaign (e.g. every mu from the common
                      frictionless preparation)
uniaxial-mu0.1-quicklook.png  quicklook.py (tools/plot_timeseries.py) of the mu = 0.1 run of seed 2013 (the jobs'
                      seed), when its time series is on this machine
"""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from . import harmonics, quicklook, stats  # noqa: E402
from .ensemble import CLASSES, GRID  # noqa: E402

COLORS = {"0": "tab:blue", "0.01": "tab:orange", "0.1": "tab:green"}
POLAR = (("density", "contacts P(theta)"), ("mean_fn", "mean f_n"), ("mean_mobilization", "mean f_t / (mu f_n)"))
TAUS = ("0", "0.5", "1")


def _band(ax, x, recs, key, color, style, label, sel, curves="curves"):
    Y = np.array([r[curves][key] for r in recs.values()], dtype=float)
    m, s, n = stats.mean_sem(Y)
    ax.plot(x[sel], m[sel], style, color=color, label=label)
    if Y.shape[0] >= 2:
        ax.fill_between(x[sel], (m - s)[sel], (m + s)[sel], color=color, alpha=0.25, lw=0)


def _curve_figures(main, out, suffix):
    """Figures 1 and 2 for the series `main` = [(mu, name, records)]; returns the paths written."""
    written = []
    load, unload = GRID <= 0.5, GRID >= 0.5
    for name, pairs in (("ens_fig1_stress", (("stress_axial", "(s_zz - (s_xx+s_yy)/2) / p"), ("s_dev", "S_dev"))),
                        ("ens_fig2_fabric", (("f_dev", "F_dev (loading)"), ("fabric_axial_norm", "(F_zz - (F_xx+F_yy)/2) / tr F")))):
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
        for ax, (key, lab) in zip(axes, pairs):
            for mu, series, rs in main:
                x = 100 * stats.mean_sem(np.array([r["curves"]["strain_dev"] for r in rs.values()], float))[0]
                _band(ax, x, rs, key, COLORS[mu], "-", "%s (n = %d)" % (series, len(rs)), load)
                if key != "f_dev":
                    _band(ax, x, rs, key, COLORS[mu], "--", None, unload)
            ax.axhline(0, color="k", lw=0.5)
            ax.set(xlabel="deviatoric strain [%]", ylabel=lab)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
        fig.suptitle("ensemble mean +- standard error (loading solid, unloading dashed)")
        fig.tight_layout()
        path = os.path.join(out, name + suffix + ".png")
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
    return written


def polar_curves(rs, quantity, tau, theta):
    """g/a0 on theta for each realization with coefficients (rows), from its a2, a4."""
    c = np.cos(theta)
    rows = []
    for r in rs.values():
        co = r["polar"].get("%s_tau%s" % (quantity, tau), {})
        if co.get("a2") is not None and co.get("a4") is not None:
            rows.append(harmonics.shape(co["a2"], co["a4"], c))
    return np.array(rows, float).reshape(len(rows), theta.size)


def _polar_figure(main, out, suffix):
    theta = np.linspace(0, 2 * np.pi, 181)
    fig, axes = plt.subplots(len(POLAR), len(TAUS), figsize=(10, 10), subplot_kw={"projection": "polar"})
    for i, (q, qlab) in enumerate(POLAR):
        for j, tau in enumerate(TAUS):
            ax = axes[i][j]
            for mu, series, rs in main:
                Y = polar_curves(rs, q, tau, theta)
                if Y.shape[0] == 0:
                    continue   # mu = 0 has no mobilization
                m, s, n = stats.mean_sem(Y)
                ax.plot(theta, m, color=COLORS[mu], lw=1.2, label="%s (n = %d)" % (series, n.max()))
                if Y.shape[0] >= 2:
                    ax.fill_between(theta, m - s, m + s, color=COLORS[mu], alpha=0.3, lw=0)
            ax.set_theta_zero_location("N")   # theta from the axial (z) direction, as in the paper
            ax.set_rlim(0, None)
            ax.tick_params(labelsize=7)
            ax.set_title("%s, tau = %s" % (qlab, tau), fontsize=9)
            if i == 0 and j == 0:
                ax.legend(fontsize=7, loc="lower left", bbox_to_anchor=(-0.25, -0.25))
    fig.suptitle("g(theta) / a0 = 1 + a2 P2 + a4 P4: ensemble mean +- standard error (theta from the axis, up)")
    fig.tight_layout()
    path = os.path.join(out, "ens_fig4_polar" + suffix + ".png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return [path]


def ensemble_figures(recs, out, runs_dir, sets):
    """sets: [(file-name suffix, {mu: series})], the main series first (report.claim_sets)."""
    os.makedirs(out, exist_ok=True)
    written = []
    for suffix, names in sets:
        main = [(mu, names[mu], recs[names[mu]]) for mu in COLORS if recs.get(names[mu])]
        if main:
            written += _curve_figures(main, out, suffix) + _polar_figure(main, out, suffix)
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
        quicklook.plot([ts], q)
        written.append(q)
    return written
