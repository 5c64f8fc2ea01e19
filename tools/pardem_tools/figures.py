"""The paper's figures from the time series of up to three runs labelled by mu (matplotlib, Agg).

fig1_sdev.png       S_dev = sigma_dev / p vs deviatoric strain (strain_dev, %), loading solid,
                    unloading dashed, every mu (paper Fig. 1)
fig2_fdev.png       F_dev vs deviatoric strain, loading half-cycle only (paper Fig. 2)
fig3_fractions.png  phi_wsl, phi_ssl, phi_wst, phi_sst vs tau over the cycle, mu = 0.1 first, then
                    the other mu (paper Fig. 3: open symbols sliding, solid sticking)
fig4_polar.png      polar plots of P(theta), mean f_n and mean f_t/(mu f_n) at tau = 0, 0.5, 1, each
                    curve scaled by its maximum, theta from the vertical (axial) direction, mirrored
                    to a full circle; a row per mu with polar data, mu = 0.1 first (paper Fig. 4)
extra_p_C_vs_v.png  p and C vs volume fraction: uniaxial loading (solid) vs isotropic loading
                    (dashed; the last isotropic phase of each ``--isotropic`` run)
extra_harmonics.png a0, a2, a4 of the harmonic fits (harmonics.py) of each polar distribution vs tau

CLI (tools/pardem-figures): ``--run MU=RUN_DIR`` (repeatable), ``--isotropic MU=RUN_DIR``
(repeatable), ``-o OUTDIR``. A figure whose inputs are missing is skipped with a printed note.
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from . import harmonics, polar  # noqa: E402
from .timeseries import TimeSeries  # noqa: E402

COLORS = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple"]
FRACTIONS = (("phi_wsl", "weak sliding", "o", "none"), ("phi_ssl", "strong sliding", "s", "none"),
             ("phi_wst", "weak sticking", "o", "full"), ("phi_sst", "strong sticking", "s", "full"))
POLAR_TAUS = (0.0, 0.5, 1.0)
POLAR_KEYS = (("density", "contacts P(theta)"), ("mean_fn", "<f_n>"), ("mean_mobilization", "<f_t / (mu f_n)>"))


class Run:
    """A labelled time series: ``label`` (the mu given on the command line, or the job's)."""

    def __init__(self, spec, color=None):
        label, sep, path = spec.partition("=")
        if not sep:
            label, path = None, spec
        self.ts = TimeSeries(path)
        self.mu = float(label) if label else self.ts.mu
        self.label = "mu = %g" % self.mu
        self.color = color


def note(msg):
    print("note: " + msg)


def _save(fig, out, name, written):
    path = os.path.join(out, name)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    written.append(path)


def _main_first(runs, mu=0.1):
    """The run with mu closest to 0.1 first (the paper's figures 3 and 4), then the others."""
    return sorted(runs, key=lambda r: (abs(r.mu - mu), r.mu))


def fig_strain_curves(runs, key, ylabel, title, unloading):
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for r in runs:
        ts = r.ts
        ax.plot(100 * ts["strain_dev"][ts.loading], ts[key][ts.loading], "-", color=r.color, label=r.label)
        if unloading:
            ax.plot(100 * ts["strain_dev"][ts.unloading], ts[key][ts.unloading], "--", color=r.color)
    ax.set(xlabel="deviatoric strain [%]", ylabel=ylabel, title=title)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    return fig


def fig_fractions(runs):
    runs = _main_first(runs)
    fig, axes = plt.subplots(1, len(runs), figsize=(5.5 * len(runs), 4.2), squeeze=False)
    for ax, r in zip(axes[0], runs):
        ts = r.ts
        rows = ts.deform
        every = max(1, int(rows.sum()) // 60)
        for key, name, marker, fill in FRACTIONS:
            ax.plot(ts["tau"][rows], ts[key][rows], "-", marker=marker, fillstyle=fill, markevery=every,
                    markersize=5, lw=0.8, label=name)
        ax.set(xlabel="tau", ylabel="fraction of contacts", title=r.label, xlim=(0, 1))
        if r.mu == 0:
            ax.text(0.5, 0.5, "mu = 0: every contact slides", transform=ax.transAxes, ha="center", fontsize=8)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("contact classes: open = sliding, solid = sticking")
    fig.tight_layout()
    return fig


def fig_polar(runs):
    fig, axes = plt.subplots(len(runs), 3, figsize=(11, 3.8 * len(runs)), squeeze=False,
                             subplot_kw={"projection": "polar"})
    for row, r in zip(axes, runs):
        groups = [(tau, r.ts.polar_at(tau)) for tau in POLAR_TAUS]
        missing = [tau for tau, g in groups if g is None]
        if missing:
            note("%s: no polar group at tau %s" % (r.label, ", ".join("%g" % t for t in missing)))
        for ax, (key, name) in zip(row, POLAR_KEYS):
            ax.set_theta_zero_location("N")   # theta = 0: the vertical, axial direction
            ax.set_theta_direction(-1)
            ax.set_title("%s, %s" % (name, r.label), fontsize=9)
            if key == "mean_mobilization" and r.mu == 0:
                ax.text(0.5, 0.5, "mu = 0: no friction", transform=ax.transAxes, ha="center")
                ax.set_axis_off()
                continue
            for k, (tau, g) in enumerate(groups):
                if g is None:
                    continue
                vals = np.asarray(getattr(g, key), dtype=np.float64)
                top = vals.max()
                if top <= 0:
                    continue
                t, v = polar.mirrored(g.theta, vals / top)
                ax.plot(t, v, color=COLORS[k], label="tau = %g" % g.tau)
            ax.set_ylim(0, 1.05)
            ax.tick_params(labelsize=7)
        row[0].legend(fontsize=7, loc="lower left", bbox_to_anchor=(-0.25, -0.15))
    fig.tight_layout()
    return fig


def fig_p_c(runs, iso):
    fig, (ap, ac) = plt.subplots(1, 2, figsize=(11, 4.5))
    for r, style, kind in [(r, "-", "uniaxial") for r in runs] + [(r, "--", "isotropic") for r in iso]:
        ts = r.ts
        # An isotropic branch is either a deform phase with equal weights (its loading half, as in
        # jobs/isotropic-mu*.toml) or an isotropic phase.
        rows = ts.loading if kind == "uniaxial" or ts.loading.any() else ts.last_phase_rows("isotropic")
        if not rows.any():
            note("%s (%s): no rows for this curve" % (r.label, kind))
            continue
        v = ts["volume_fraction"][rows]
        ok = ts["pressure"][rows] > 0
        ap.plot(v[ok], ts["pressure"][rows][ok], style, color=r.color, label="%s, %s" % (kind, r.label))
        ac.plot(v, ts["coordination"][rows], style, color=r.color, label="%s, %s" % (kind, r.label))
    ap.set(xlabel="volume fraction v", ylabel="p", yscale="log", title="pressure")
    ac.set(xlabel="volume fraction v", ylabel="C", title="coordination number")
    for a in (ap, ac):
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    return fig


def fig_harmonics(runs):
    fig, axes = plt.subplots(3, 3, figsize=(12, 9), sharex=True)
    for r in runs:
        taus = [g.tau for g in r.ts.polar]
        fits = [harmonics.fit_group(g) for g in r.ts.polar]
        for col, (key, name) in enumerate(POLAR_KEYS):
            if key == "mean_mobilization" and r.mu == 0:
                continue
            for row, coef in enumerate(("a0", "a2", "a4")):
                axes[row, col].plot(taus, [getattr(f[key], coef) for f in fits], "o-", color=r.color, label=r.label)
    for col, (key, name) in enumerate(POLAR_KEYS):
        axes[0, col].set_title(name)
        axes[2, col].set_xlabel("tau")
        for row, coef in enumerate(("a0", "a2", "a4")):
            axes[row, col].set_ylabel(coef)
            axes[row, col].grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("g(theta) ~ a0 (1 + a2 P2(cos theta) + a4 P4(cos theta)), solid-angle weighted bin fits")
    fig.tight_layout()
    return fig


def make_figures(run_specs, iso_specs=(), out="."):
    """Write every figure its inputs allow; returns the paths written."""
    os.makedirs(out, exist_ok=True)
    runs = [Run(s) for s in run_specs]
    palette = {}
    for r in sorted(runs, key=lambda r: r.mu):
        r.color = palette.setdefault(r.mu, COLORS[len(palette) % len(COLORS)])
    iso = [Run(s) for s in iso_specs]
    for r in iso:
        r.color = palette.setdefault(r.mu, COLORS[len(palette) % len(COLORS)])
    written = []
    deform = [r for r in runs if r.ts.deform.any()]
    for r in runs:
        if r not in deform:
            note("%s (%s): no deform rows, left out of the strain and tau figures" % (r.label, r.ts.path))
    if deform:
        curves = sorted(deform, key=lambda r: r.mu)
        _save(fig_strain_curves(curves, "s_dev", "S_dev = sigma_dev / p", "stress anisotropy (loading solid, unloading dashed)", True),
              out, "fig1_sdev.png", written)
        _save(fig_strain_curves(curves, "f_dev", "F_dev", "fabric anisotropy (loading)", False),
              out, "fig2_fdev.png", written)
        _save(fig_fractions(deform), out, "fig3_fractions.png", written)
    else:
        note("no run with deform rows: figures 1-3 skipped")
    with_polar = _main_first([r for r in runs if r.ts.polar])
    if with_polar:
        _save(fig_polar(with_polar), out, "fig4_polar.png", written)
        _save(fig_harmonics(sorted(with_polar, key=lambda r: r.mu)), out, "extra_harmonics.png", written)
    else:
        note("no polar groups (output.polar_tau): fig4_polar and extra_harmonics skipped")
    if iso and deform:
        _save(fig_p_c(sorted(deform, key=lambda r: r.mu), iso), out, "extra_p_C_vs_v.png", written)
    else:
        note("extra_p_C_vs_v skipped: it needs --isotropic runs and runs with deform rows")
    return written


def main(argv=None):
    ap = argparse.ArgumentParser(prog="pardem-figures", description=__doc__.splitlines()[0])
    ap.add_argument("--run", action="append", default=[], metavar="MU=RUN_DIR",
                    help="a uniaxial run labelled by its mu (repeatable; MU= may be omitted)")
    ap.add_argument("--isotropic", action="append", default=[], metavar="MU=RUN_DIR",
                    help="an isotropic-loading run for extra_p_C_vs_v (repeatable)")
    ap.add_argument("-o", "--output", default="figures", metavar="OUTDIR")
    args = ap.parse_args(argv)
    if not args.run:
        ap.error("give at least one --run MU=RUN_DIR")
    for path in make_figures(args.run, args.isotropic, args.output):
        print("wrote " + path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
