"""Quick look at one or more pardem-mpi time series: S_dev and F_dev against deviatoric strain
(deform phases; loading solid, unloading dashed), pressure and coordination against tau.
With --triaxial (the default when no file has deform rows but one has a stress-controlled phase
that prescribes an axis's strain: triaxial, mixed): q/p and the volumetric strain against the
axial strain of those phases, one curve per phase.

usage: tools/plot_timeseries.py RUN/timeseries.h5 [more.h5 ...] -o out.png [--triaxial] [--axis z]
"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .timeseries import TimeSeries  # noqa: E402


def deform_rows(ts):
    keep = ~np.isnan(ts["tau"])
    return {k: ts[k][keep] for k in ("tau", "strain_dev", "s_dev", "f_dev", "pressure", "coordination")}


def _label(ts, path):
    label = ts.attrs.get("job_file", path)
    return label.decode() if isinstance(label, bytes) else str(label)


def servo_curves(ts, axis=2):
    """Per stress-controlled phase that prescribes an axis's strain: (phase name, axial strain,
    q/p, volumetric strain) of its rows (compression positive; strains relative to the strain
    reference of the phase: a triaxial or mixed phase with strain_from = "phase" starts at 0)."""
    curves = []
    qp, ev = ts.q_over_p(axis), ts.strain_vol()
    for k in ts.servo_phases(deviatoric=True):
        rows = ts["phase"] == k
        name = ts.phases[k].get("name", str(k)) if k < len(ts.phases) else str(k)
        curves.append((name, ts["strain"][rows, axis], qp[rows], ev[rows]))
    return curves


def plot_triaxial(files, output, axis=2):
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.5))
    a = "xyz"[axis]
    for path in files:
        ts = TimeSeries(path)
        label = _label(ts, path)
        for name, eps, qp, ev in servo_curves(ts, axis):
            line, = ax[0].plot(100 * eps, qp, "-", label="%s: %s" % (label, name))
            ax[1].plot(100 * eps, 100 * ev, "-", color=line.get_color())
    ax[0].set(xlabel="axial strain eps_%s%s [%%]" % (a, a), ylabel="q / p",
              title="stress ratio, q = sigma_%s%s - (other two) / 2" % (a, a))
    ax[1].set(xlabel="axial strain eps_%s%s [%%]" % (a, a), ylabel="volumetric strain 1 - V/V0 [%]",
              title="volume (compression positive, < 0: dilatancy)")
    for x in ax.flat:
        x.grid(alpha=0.3)
    ax[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(output, dpi=120)
    plt.close(fig)
    print("wrote", output)


def wants_triaxial(files):
    """No file has deform rows, and one has a stress-controlled phase with a prescribed strain."""
    series = [TimeSeries(p) for p in files]
    return not any(np.any(ts.deform) for ts in series) and any(ts.servo_phases(deviatoric=True) for ts in series)


def plot(files, output):
    fig, ax = plt.subplots(2, 2, figsize=(11, 8))
    for path in files:
        ts = TimeSeries(path)
        label = _label(ts, path)
        d = deform_rows(ts)
        if len(d["tau"]) == 0:
            continue
        load = d["tau"] <= 0.5
        unload = d["tau"] >= 0.5
        for key, a in (("s_dev", ax[0, 0]), ("f_dev", ax[0, 1])):
            line, = a.plot(100 * d["strain_dev"][load], d[key][load], "-", label=label)
            a.plot(100 * d["strain_dev"][unload], d[key][unload], "--", color=line.get_color())
        ax[1, 0].plot(d["tau"], d["pressure"], label=label)
        ax[1, 1].plot(d["tau"], d["coordination"], label=label)
    ax[0, 0].set(xlabel="deviatoric strain [%]", ylabel="S_dev = sigma_dev / p", title="stress anisotropy")
    ax[0, 1].set(xlabel="deviatoric strain [%]", ylabel="F_dev", title="fabric anisotropy")
    ax[1, 0].set(xlabel="tau", ylabel="p", title="pressure")
    ax[1, 1].set(xlabel="tau", ylabel="C", title="coordination number")
    for a in ax.flat:
        a.grid(alpha=0.3)
    ax[0, 0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(output, dpi=120)
    plt.close(fig)
    print("wrote", output)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="+")
    ap.add_argument("-o", "--output", default="timeseries.png")
    ap.add_argument("--triaxial", action="store_true",
                    help="q/p and volumetric strain against the axial strain of the stress-controlled phases "
                         "(the default when no file has deform rows and one has such a phase)")
    ap.add_argument("--axis", choices="xyz", default="z", help="the axial direction of --triaxial (default z)")
    args = ap.parse_args(argv)
    if args.triaxial or wants_triaxial(args.files):
        plot_triaxial(args.files, args.output, "xyz".index(args.axis))
    else:
        plot(args.files, args.output)


if __name__ == "__main__":
    main()
