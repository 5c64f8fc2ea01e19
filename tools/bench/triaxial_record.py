#!/usr/bin/python3
"""The record of a triaxial run (jobs/triaxial.toml): how well the servo held the lateral stress,
and the test's curve in a few numbers (q/p and volumetric strain against axial strain).
usage: tools/bench/triaxial_record.py RUN_DIR [--out FILE.md] [--settle STRAIN]
  --settle: the axial strain after which the servo counts as settled (default 0.005).
Reads RUN_DIR/timeseries.h5 through pardem_tools.timeseries; prints and writes Markdown."""
import argparse
import sys
from pathlib import Path

import numpy as np

from pardem_tools.timeseries import TimeSeries


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("--out")
    ap.add_argument("--settle", type=float, default=0.005)
    a = ap.parse_args()
    ts = TimeSeries(str(Path(a.run) / "timeseries.h5"))
    control = ts["control"]
    tri = (control[:, 0] == 1) & (control[:, 1] == 1) & (control[:, 2] == 0)
    if not tri.any():
        sys.exit("triaxial_record: no rows with x, y under stress control and z under strain control")
    target, servo = ts["stress_target"][tri], ts["stress_servo"][tri]
    stress = ts["stress"][tri].reshape(-1, 9)
    ez = ts["strain"][tri][:, 2]
    lat = np.abs(servo[:, :2] / target[:, :2] - 1).max(axis=1)
    lat_total = np.abs(np.stack([stress[:, 0], stress[:, 4]], 1) / target[:, :2] - 1).max(axis=1)
    settled = ez >= a.settle
    qp, ev, vf = ts["q_over_p"][tri], ts["strain_vol"][tri], ts["volume_fraction"][tri]
    peak = int(np.argmax(qp))
    rows = [("rows (triaxial phase)", f"{tri.sum()}"),
            ("target lateral stress", f"{target[0, 0]:.6g}"),
            ("axial strain at the end", f"{ez[-1]:.4f}"),
            ("max abs lateral error, contact stress the servo holds, all rows", f"{lat.max():.3e}"),
            (f"... rows after axial strain {a.settle:g} (settled)", f"{lat[settled].max():.3e}"),
            ("... median over the settled rows", f"{np.median(lat[settled]):.3e}"),
            ("max abs lateral error of the time series' stress (contact + kinetic), settled rows",
             f"{lat_total[settled].max():.3e}"),
            ("q/p peak (axial strain)", f"{qp[peak]:.4f} ({ez[peak]:.4f})"),
            ("q/p at the end", f"{qp[-1]:.4f}"),
            ("volumetric strain 1 - V/V0 at the peak, at the end (compaction positive)", f"{ev[peak]:.4f}, {ev[-1]:.4f}"),
            ("volume fraction at the start, at the end", f"{vf[0]:.4f}, {vf[-1]:.4f}")]
    text = "\n".join([f"# Triaxial record: {a.run}", "", "| quantity | value |", "|---|---|"] +
                     [f"| {k} | {v} |" for k, v in rows]) + "\n"
    print(text)
    if a.out:
        Path(a.out).write_text(text)


if __name__ == "__main__":
    main()
