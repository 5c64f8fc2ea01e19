"""accuracy.py's report: the Markdown tables and the figures (error against wall time with the
Pareto front and the chaos floors; differences along the run)."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from accuracy_plan import SCENES


def fmt(x, spec=".2e"):
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, spec)


def band(s: dict, code: str, integ: str, N, amp: float, q: str):
    for f in s["floors"].values():
        if f["code"] == code and f["integrator"] == integ and f["amp"] == amp and (N is None or f["N"] == N) and q in f:
            return f[q]
    return None


def markdown(rep: dict) -> str:
    L = ["# Bulk accuracy against run time (tools/bench/accuracy.py)", "",
         f"{rep['date']}, {rep['machine']}; command `{rep['command']}`; pardem-mpi binary "
         f"{rep['binary']} (sha256 {rep['binary_sha']}), {rep['np']} MPI ranks.", "",
         "Metric (docs/accuracy.md): at the rows of the run compared with (matched tau, linear "
         "interpolation), e_S = RMS(S_dev - S_dev_ref) / range(S_dev_ref), e_p = RMS(p/p_ref - 1), "
         "e_F = RMS(F_dev - F_dev_ref) / range(F_dev_ref), over the window (S_dev, F_dev: the "
         "magnitudes sqrt(3 J2)). Runs are compared with the reference (smallest dt); a floor run "
         "(one x coordinate of the packing + amp, absolute) with the same run unperturbed. Wall: "
         "the run's 'done: ... s wall' (minimum over the timed repeats) or LAMMPS's 'Loop time'; "
         "cpu share = CPU time of the ranks / (elapsed x ranks) of the best repeat (below ~0.9: "
         "another load took cores, or a short run dominated by start-up).", ""]
    for scene, s in rep["scenes"].items():
        cfg = SCENES[scene]
        w = s["window"]
        we = s["window_early"]
        L += [f"## Scene {scene} ({cfg['job']}, window tau {w[0]:g} -> {w[1]:g}, early window "
              f"tau {we[0]:g} -> {we[1]:g}; reference {s['reference']})", ""]
        if s["tc_min"]:
            L += [f"tc_min = {s['tc_min']:.6g}; dt = tc_min/50 = {s['dt_tc50']:.6g}.", ""]
        full = s["window_full"] is not None
        L += ["### Chaos floors (min - max over the perturbed particles)", "",
              "| floor: code, integrator, dt, perturbation | runs | e_S | e_p | e_F | e_S early |" +
              (" e_S full cycle | e_p full cycle | e_F full cycle |" if full else ""),
              "|---|---:|---:|---:|---:|---:|" + ("---:|---:|---:|" if full else "")]
        for k, f in sorted(s["floors"].items(), key=lambda kv: (kv[1]["code"], kv[1]["integrator"], kv[1]["N"], kv[1]["amp"])):
            def rng(q):
                return f"{fmt(f[q][0])} - {fmt(f[q][1])}" if q in f else "-"
            L.append(f"| {k} | {len(f['runs'])} | {rng('s')} | {rng('p')} | {rng('f')} | {rng('s_early')} |" +
                     (f" {rng('s_full')} | {rng('p_full')} | {rng('f_full')} |" if full else ""))
        L += ["", "### Runs", "",
              "| code | run | integrator | dt | skin | rows every | steps | rebuilds | wall (s) | cpu share | "
              "e_S | e_p | e_F | max abs S | max rel p | e_S early | e_p early |" + (" e_S full | e_p full | e_F full |" if full else ""),
              "|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|" + ("---:|---:|---:|" if full else "")]
        order = {"ref": 0, "sweep": 1, "skin": 2, "cadence": 3, "floor": 4}
        for r in sorted(s["runs"], key=lambda x: (x["code"], order.get(x["role"], 9), x["integrator"], -(x["N"] or 0), x["label"])):
            e = r.get("err", {})
            every = f"{r['every_scale'] * SCENES[scene]['every_per_N']:g} tc_min" if r.get("every_scale") else "4 tc_min"
            cells = [r["code"], r["label"], r["integrator"], f"tc_min/{r['N']}", f"{r['skin']:g}", every,
                     r.get("steps", "-"), r.get("rebuilds", "-"), fmt(r.get("wall_s"), ".2f"),
                     fmt(r.get("cpu_share_best"), ".2f"),
                     fmt(e.get("s")), fmt(e.get("p")), fmt(e.get("f")), fmt(e.get("s_max")), fmt(e.get("p_max")),
                     fmt(r.get("err_early", {}).get("s")), fmt(r.get("err_early", {}).get("p"))]
            if full:
                ef = r.get("err_full", {})
                cells += [fmt(ef.get("s")), fmt(ef.get("p")), fmt(ef.get("f"))]
            L.append("| " + " | ".join(str(c) for c in cells) + " |")
        sk = [r for r in s["runs"] if "err_vs_N50" in r]
        if sk:
            L += ["", "Skin and output cadence against the same run with skin 0.1 and the default "
                  "cadence (predictor, tc_min/50):", "",
                  "| run | skin | rebuilds | wall (s) | e_S | e_p | e_F |" + (" e_S full | e_F full |" if full else ""),
                  "|---|---:|---:|---:|---:|---:|---:|" + ("---:|---:|" if full else "")]
            for r in sorted(sk, key=lambda x: (x["role"], x["skin"], x.get("every_scale", 1))):
                e = r["err_vs_N50"]
                ef = r.get("err_vs_N50_full", {})
                L.append(f"| {r['label']} | {r['skin']:g} | {r.get('rebuilds')} | {fmt(r.get('wall_s'), '.2f')} | "
                         f"{fmt(e.get('s'))} | {fmt(e.get('p'))} | {fmt(e.get('f'))} |" +
                         (f" {fmt(ef.get('s'))} | {fmt(ef.get('f'))} |" if full else ""))
        lm = [r for r in s["runs"] if "err_lagfix" in r]
        if lm:
            L += ["", "LAMMPS with its stress taken one step earlier in tau (its thermo virial lags the box "
                  "by one step, see docs/accuracy.md):", "",
                  "| run | dt | wall (s) | e_S as printed | e_S lag-corrected | e_p as printed | e_p lag-corrected |",
                  "|---|---|---:|---:|---:|---:|---:|"]
            for r in sorted(lm, key=lambda x: (x["role"], -x["N"], x["label"])):
                e, f = r["err"], r["err_lagfix"]
                L.append(f"| {r['label']} | tc_min/{r['N']} | {fmt(r.get('wall_s'), '.2f')} | {fmt(e.get('s'))} | "
                         f"{fmt(f.get('s'))} | {fmt(e.get('p'))} | {fmt(f.get('p'))} |")
        if s.get("lammps_vs_pardem_ref"):
            m = s["lammps_vs_pardem_ref"]
            L += ["", f"LAMMPS reference against pardem-mpi's reference (a model difference: mass-scaled "
                      f"damping, no rotational background damping, not an error): e_S = {fmt(m.get('s'))}, "
                      f"e_p = {fmt(m.get('p'))}."]
        L.append("")
    return "\n".join(L) + "\n"


def pareto(points):
    """Non-dominated (wall, err) points, sorted by wall."""
    front, best = [], float("inf")
    for w, e in sorted(points):
        if e < best:
            front.append((w, e))
            best = e
    return front


def figure(rep: dict, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import LogLocator, ScalarFormatter
    scenes = list(rep["scenes"])
    qs = [("err", "s", "S_dev: RMS / range"), ("err", "p", "p: RMS relative"),
          ("err", "f", "F_dev: RMS / range"), ("err_early", "s", "S_dev (early window): RMS / range")]
    fig, axes = plt.subplots(len(scenes), len(qs), figsize=(21, 5.0 * len(scenes)), squeeze=False)
    style = {("pardem", "predictor"): ("o-", "C0", "pardem-mpi predictor"),
             ("pardem", "half-step"): ("s--", "C1", "pardem-mpi half-step"),
             ("lammps", "LAMMPS (half-step)"): ("^:", "C3", "LAMMPS gran/hooke/history (vs LAMMPS ref.)")}
    for i, scene in enumerate(scenes):
        s = rep["scenes"][scene]
        for j, (ek, q, title) in enumerate(qs):
            fq = q if ek == "err" else q + "_early"  # the floors' key
            ax = axes[i][j]
            pts = []
            for key, (mk, col, lab) in style.items():
                rs = sorted([r for r in s["runs"] if r["code"] == key[0] and r["integrator"] == key[1]
                             and r["role"] == "sweep" and q in r.get(ek, {})], key=lambda r: r["wall_s"])
                if not rs:
                    continue
                ax.plot([r["wall_s"] for r in rs], [r[ek][q] for r in rs], mk, color=col, label=lab, ms=6)
                for r in rs:
                    ax.annotate(f"/{r['N']}", (r["wall_s"], r[ek][q]), textcoords="offset points",
                                xytext=(4, 4), fontsize=7, color=col)
                if key[0] == "pardem":
                    pts += [(r["wall_s"], r[ek][q]) for r in rs]
            lm = sorted([r for r in s["runs"] if ek == "err" and r["role"] == "sweep" and q in r.get("err_lagfix", {})],
                        key=lambda r: r["wall_s"])
            if lm:
                ax.plot([r["wall_s"] for r in lm], [r["err_lagfix"][q] for r in lm], "^:", color="C3",
                        mfc="none", ms=6, label="LAMMPS, stress lag of one step removed")
            sk = [r for r in s["runs"] if r["role"] == "skin" and q in r.get(ek, {})]
            if sk:
                ax.plot([r["wall_s"] for r in sk], [r[ek][q] for r in sk], "D", color="C2", ms=5,
                        label="pardem-mpi skin 0.05 / 0.2 / 0.4 (predictor, tc/50)")
                for r in sk:
                    ax.annotate(f"skin {r['skin']:g}", (r["wall_s"], r[ek][q]), textcoords="offset points",
                                xytext=(4, -10), fontsize=7, color="C2")
                pts += [(r["wall_s"], r[ek][q]) for r in sk]
            if pts:
                fr = pareto(pts)
                ax.step([w for w, _ in fr] + [max(w for w, _ in pts) * 1.3], [e for _, e in fr] + [fr[-1][1]],
                        where="post", color="k", lw=1.0, alpha=0.6, label="Pareto front (pardem-mpi)")
            sat = band(s, "pardem", "predictor", 50, 1e-6, fq)
            if sat:
                ax.axhspan(sat[0] / 1.1, sat[1] * 1.1, color="0.55", alpha=0.35,
                           label=f"chaos floor: +1e-6 on one x, tc/50 ({sat[0]:.1e} - {sat[1]:.1e})")
            lin = band(s, "pardem", "predictor", max(r["N"] for r in s["runs"]), 1e-12, fq)
            if lin:
                ax.axhspan(lin[0] / 1.1, lin[1] * 1.1, color="C4", alpha=0.25,
                           label=f"floor of +1e-12 at the reference dt ({lin[0]:.1e} - {lin[1]:.1e})")
            lsat = band(s, "lammps", "LAMMPS (half-step)", 50, 1e-6, fq)
            if lsat:
                ax.axhline(lsat[1], color="C3", ls="-.", lw=0.9, label=f"LAMMPS chaos floor (+1e-6, tc/50: {lsat[1]:.1e})")
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.xaxis.set_major_formatter(ScalarFormatter())
            ax.xaxis.set_minor_locator(LogLocator(subs=(2, 5)))
            ax.xaxis.set_minor_formatter(ScalarFormatter())
            ax.tick_params(axis="x", which="minor", labelsize=7)
            ax.set_xlabel("wall time of the run (s, 2 ranks)")
            ax.set_ylabel(f"error of {title}")
            w = s["window"] if ek == "err" else s["window_early"]
            ax.set_title(f"{scene} ({SCENES[scene]['job']}), tau {w[0]:g} -> {w[1]:g}: {title.split(':')[0]}", fontsize=9)
            ax.grid(True, which="both", alpha=0.25)
            if j == 0:
                ax.legend(fontsize=7, loc="best")
    fig.suptitle("Error of the bulk curves against a small-dt reference (quick: tc_min/400, paper scene: tc_min/200) vs run time; "
                 "labels: dt = tc_min / N", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def divergence_figure(rep: dict, path: Path) -> None:
    """How differences grow along the run: |S_dev - S_dev_ref|(tau) and |p/p_ref - 1|(tau)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    scenes = list(rep["scenes"])
    fig, axes = plt.subplots(len(scenes), 2, figsize=(14, 4.6 * len(scenes)), squeeze=False)
    for i, scene in enumerate(scenes):
        s = rep["scenes"][scene]
        d = s["divergence"]
        ref = s["reference"]
        curves = [(f"predictor-N{N}", f"dt = tc/{N} vs the reference", plt.cm.viridis(k / 4.5), "-")
                  for k, N in enumerate((10, 20, 50, 100, 200))]
        curves += [(f"{ref}-pert1", "+1e-12 vs unperturbed, both at the reference dt", "C3", "-"),
                   (f"{ref}-a1e-06-p1", "+1e-6 vs unperturbed, both at the reference dt", "C1", "-"),
                   ("predictor-N50-a1e-06-p1", "+1e-6 vs unperturbed, both tc/50", "C1", "--"),
                   ("predictor-N50-a0.0001-p1", "+1e-4 vs unperturbed, both tc/50", "C5", "--"),
                   ("skin0.4-N50 vs predictor-N50", "skin 0.4 vs 0.1, both tc/50", "0.4", ":")]
        for j, (q, lab) in enumerate((("s", "|S_dev - S_dev,ref|"), ("p", "|p / p_ref - 1|"))):
            ax = axes[i][j]
            for key, name, col, ls in curves:
                if key in d and q in d[key]:
                    y = np.maximum(np.array(d[key][q]), 1e-17)
                    ax.semilogy(d[key]["tau"], y, ls, color=col, lw=1.0, label=name)
            ax.set_xlabel("tau")
            ax.set_ylabel(lab)
            ax.set_title(f"{scene}: {lab} along the run", fontsize=9)
            ax.grid(True, which="both", alpha=0.25)
            if j == 0:
                ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
