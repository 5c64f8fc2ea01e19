"""Quick look at one or more pardem-mpi time series: S_dev and F_dev against deviatoric strain
(deform phases; loading solid, unloading dashed), pressure and coordination against tau.

usage: tools/plot_timeseries.py RUN/timeseries.h5 [more.h5 ...] -o out.png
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


def plot(files, output):
    fig, ax = plt.subplots(2, 2, figsize=(11, 8))
    for path in files:
        ts = TimeSeries(path)
        label = ts.attrs.get("job_file", path)
        label = label.decode() if isinstance(label, bytes) else str(label)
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
    args = ap.parse_args(argv)
    plot(args.files, args.output)


if __name__ == "__main__":
    main()
