#!/usr/bin/python3
"""The contact laws at the paper's scene (issue 31): the uniaxial cycle's records of the series of
jobs/laws/campaign.toml (linear law, Hertz-Mindlin, rolling resistance; one seed each) side by side:
a table of the cycle's scalars (Markdown, printed and written between the markers of
docs/contact-laws.md) and the figure docs/figures/contact-laws.png (S_dev, F_dev, the pressure and
the sliding fraction against tau).
usage: tools/bench/law_compare.py [--records docs/laws/records] [--doc docs/contact-laws.md]
       [--figure docs/figures/contact-laws.png] [--seed 2013]"""
import argparse
import json
import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SERIES = [("linear-mu0.1", "linear"), ("hertz-mu0.1", "Hertz-Mindlin"), ("rolling-mu0.1", "linear + rolling mu_r = 0.1")]
ROWS = [("p0", "p at v0 (start of the cycle)", "%.1f"),
        ("C0", "coordination number at v0", "%.3f"),
        ("s_dev_peak", "S_dev peak (smoothed)", "%.4f"),
        ("s_dev_peak_strain", "strain of the S_dev peak (%)", "%.2f"),
        ("f_dev_peak", "F_dev peak (smoothed)", "%.4f"),
        ("f_dev_peak_strain", "strain of the F_dev peak (%)", "%.2f"),
        ("s_dev_tau0.5", "S_dev at the reversal (tau = 0.5)", "%.4f"),
        ("f_dev_tau0.5", "F_dev at the reversal", "%.4f"),
        ("sliding_mean_loading", "mean sliding fraction, loading", "%.4f"),
        ("max_inertial_number", "largest inertial number", "%.2e")]
BEGIN, END = "<!-- law_compare: begin -->", "<!-- law_compare: end -->"


def load(records, seed):
    out = []
    for name, label in SERIES:
        path = os.path.join(records, name, "seed%d.json" % seed)
        if not os.path.exists(path):
            sys.exit("missing record %s: run tools/pardem-ensemble --config jobs/laws/campaign.toml run --series %s"
                     % (path, name))
        with open(path) as f:
            out.append((label, json.load(f)))
    return out


def table(recs):
    lines = ["| quantity | " + " | ".join(label for label, _ in recs) + " |",
             "|---|" + "---|" * len(recs)]
    for key, what, fmt in ROWS:
        cells = [fmt % r["scalars"][key] if r["scalars"].get(key) is not None else "-" for _, r in recs]
        lines.append("| %s | %s |" % (what, " | ".join(cells)))
    lines.append("| wall minutes (1 rank) | %s |" % " | ".join("%.1f" % (r.get("wall_minutes") or 0) for _, r in recs))
    return "\n".join(lines)


def figure(recs, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    tau = np.linspace(0.0, 1.0, 201)
    fig, ax = plt.subplots(2, 2, figsize=(10, 7))
    for (label, r), style in zip(recs, ["-", "--", ":"]):
        c = r["curves"]
        ax[0, 0].plot(tau, c["s_dev_signed"], style, label=label)
        ax[0, 1].plot(tau, c["f_dev_signed"], style, label=label)
        ax[1, 0].plot(tau, np.array(c["pressure"]) / r["scalars"]["p0"], style, label=label)
        ax[1, 1].plot(tau, c["phi_ssl"] if "phi_ssl" in c else np.zeros_like(tau), style, label=label)
    for a, t in zip(ax.flat, ["S_dev (signed)", "F_dev (signed)", "p / p0", "phi_ssl (strong contacts sliding)"]):
        a.set_xlabel("tau")
        a.set_title(t)
        a.grid(alpha=0.3)
    ax[0, 0].legend(fontsize=8)
    fig.suptitle("The paper's cycle at N = 9261, mu = 0.1, one seed: three contact laws")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--records", default=os.path.join(ROOT, "docs", "laws", "records"))
    ap.add_argument("--doc", default=os.path.join(ROOT, "docs", "contact-laws.md"))
    ap.add_argument("--figure", default=os.path.join(ROOT, "docs", "figures", "contact-laws.png"))
    ap.add_argument("--seed", type=int, default=2013)
    a = ap.parse_args()
    recs = load(a.records, a.seed)
    text = table(recs)
    print(text)
    if os.path.exists(a.doc):
        doc = open(a.doc).read()
        if BEGIN in doc and END in doc:
            doc = doc[:doc.index(BEGIN) + len(BEGIN)] + "\n" + text + "\n" + doc[doc.index(END):]
            open(a.doc, "w").write(doc)
    figure(recs, a.figure)


if __name__ == "__main__":
    main()
