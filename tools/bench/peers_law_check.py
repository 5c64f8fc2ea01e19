#!/usr/bin/python3
"""Two spheres in each peer against pardem-mpi's contact law: is peers.py's mapping of the base
job's [contact] (peers_laws.pair_lines) the same law in LAMMPS and LIGGGHTS?

Each case is two overlapping spheres with fixed positions, velocities and spins (no integrator:
the peer runs N steps of its pair style only, so its springs grow by exactly N dt times the
relative velocity, the way pardem-mpi's grow). The peer's forces and torques after N steps are
compared with pardem-mpi's formulas (docs/physics.md, evaluated here in Python with the same
step-by-step spring and Coulomb update); the table gives the largest difference relative to the
largest component. Cases: an unlike pair (radii 1 and 0.8 x radius_mean) sticking, the same pair
sliding (every spring at its limit), the mean pair sticking, each without and with spins.
    tools/bench/peers_law_check.py --job jobs/hertz-uniaxial.toml     # lammps-granular, liggghts
    tools/bench/peers_law_check.py --job jobs/rolling-uniaxial.toml --contact-velocity full
Exact mappings agree to rounding (1e-12); README ("The scene and how each code's parameters map")
lists what is expected to differ (e.g. LAMMPS's contact velocity with the full radii)."""
from __future__ import annotations

import argparse
import math
import subprocess
import sys
from pathlib import Path

from bench_common import REPO
from peers_laws import pair_lines, unsupported
from peers_scene import load_scene

DT = 1e-3
N_STEPS = 10
NORMAL = (0.6, 0.8, 0.0)  # from sphere 2 to sphere 1


def sub(a, b): return tuple(x - y for x, y in zip(a, b))
def add(a, b): return tuple(x + y for x, y in zip(a, b))
def sc(s, a): return tuple(s * x for x in a)
def dot(a, b): return sum(x * y for x, y in zip(a, b))
def norm(a): return math.sqrt(dot(a, a))
def cross(a, b): return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def cases(r_mean: float) -> list[dict]:
    """(name, radii, overlap, velocities, spins) of the checked contacts."""
    v1, v2 = (0.1, -0.2, 0.05), (-0.05, 0.1, 0.02)
    w1, w2 = (0.3, -0.1, 0.2), (0.1, 0.2, -0.3)
    zero = (0.0, 0.0, 0.0)
    out = []
    for name, ai, aj, s, sw in (("unlike, sticking", 1.0, 0.8, 0.05, 0.05),
                                ("unlike, sliding", 1.0, 0.8, 2.0, 20.0),
                                ("mean pair, sticking", 1.0, 1.0, 0.05, 0.05)):
        for spin in (False, True):  # sliding with spins: the rolling spring at its limit too
            out.append({"name": name + (", spins" if spin else ""), "ai": ai * r_mean,
                        "aj": aj * r_mean, "delta": 0.018 * r_mean, "vi": sc(s, v1), "vj": sc(s, v2),
                        "wi": sc(sw / r_mean, w1) if spin else zero,
                        "wj": sc(sw / r_mean, w2) if spin else zero})
    return out


def law_terms(scene, ai: float, aj: float, delta: float) -> dict:
    """pardem-mpi's normal spring force, kt, gamma_n, gamma_t for this pair and overlap."""
    c, rho = scene.contact, scene.density
    mi, mj = rho * 4 / 3 * math.pi * ai ** 3, rho * 4 / 3 * math.pi * aj ** 3
    m, r_eff = mi * mj / (mi + mj), ai * aj / (ai + aj)
    if scene.law == "hertz_mindlin":
        h = scene.hertz()
        s_n, s_t = 2 * h["e_star"] * math.sqrt(r_eff * delta), 8 * h["g_star"] * math.sqrt(r_eff * delta)
        damp = -2 * math.sqrt(5 / 6) * h["beta"]
        return {"fe": 4 / 3 * h["e_star"] * math.sqrt(r_eff) * delta ** 1.5, "kt": s_t,
                "gn": damp * math.sqrt(s_n * m), "gt": damp * math.sqrt(s_t * m), "R": r_eff}
    return {"fe": float(c["kn"]) * delta, "kt": float(c.get("kt", 0.0)), "R": r_eff,
            "gn": float(c.get("gamma_n", 0.0)), "gt": float(c.get("gamma_t", 0.0))}


def limited(trial, spring, stiff, damp, vel, limit):
    """Coulomb-type limit of a trial force; at the limit the spring gives the limited force."""
    size = norm(trial)
    if size <= limit or size == 0.0:
        return trial, spring
    f = sc(limit / size, trial)
    return f, sc(-1.0 / stiff, add(f, sc(damp, vel))) if stiff > 0 else (0.0, 0.0, 0.0)


def pardem_forces(scene, case: dict, full_radii: bool = False) -> tuple:
    """Force on sphere 1 and torques on both after N_STEPS, by pardem-mpi's law (full_radii: with
    LAMMPS's contact velocity, the spins times the radii instead of a - delta / 2)."""
    ai, aj, delta, n = case["ai"], case["aj"], case["delta"], NORMAL
    t = law_terms(scene, ai, aj, delta)
    dv = sub(case["vi"], case["vj"])
    fn = t["fe"] - t["gn"] * dot(dv, n)
    li, lj = ai - delta / 2, aj - delta / 2
    ci, cj = (ai, aj) if full_radii else (li, lj)
    vc = add(dv, cross(n, add(sc(ci, case["wi"]), sc(cj, case["wj"]))))
    vt = sub(vc, sc(dot(vc, n), n))
    roll = scene.resistance("rolling")
    vr = sc(-t["R"], cross(n, sub(case["wi"], case["wj"])))
    mu, xi, xr = float(scene.contact.get("mu", 0.0)), (0.0,) * 3, (0.0,) * 3
    ft, fr = (0.0,) * 3, (0.0,) * 3
    for _ in range(N_STEPS):
        xi = add(xi, sc(DT, vt))
        ft, xi = limited(sub(sc(-t["kt"], xi), sc(t["gt"], vt)), xi, t["kt"], t["gt"], vt,
                         mu * max(fn, 0.0))
        if roll:
            xr = add(xr, sc(DT, vr))
            fr, xr = limited(sub(sc(-roll["k"], xr), sc(roll["gamma"], vr)), xr, roll["k"],
                             roll["gamma"], vr, roll["mu"] * max(fn, 0.0))
    f = add(sc(fn, n), ft)
    ti = add(sc(-li, cross(n, ft)), sc(t["R"], cross(n, fr)))
    tj = add(sc(-lj, cross(n, ft)), sc(-t["R"], cross(n, fr)))
    return f, ti, tj


def peer_input(scene, flavor: str, case: dict, steps: int) -> tuple[str, str]:
    """The peer's input (two spheres, no integrator) and its data file."""
    lig = flavor == "liggghts"
    r = case["ai"] + case["aj"] - case["delta"]
    x2 = tuple(5.0 - r * c for c in NORMAL)
    data = ["two spheres (peers_law_check.py)", "", "2 atoms", "1 atom types", ""]
    data += [f"-10 20 {a}lo {a}hi" for a in "xyz"] + ["", "Atoms # sphere", ""]
    data += [f"1 1 {2 * case['ai']!r} {scene.density!r} 5.0 5.0 5.0",
             f"2 1 {2 * case['aj']!r} {scene.density!r} {x2[0]!r} {x2[1]!r} {x2[2]!r}",
             "", "Velocities", ""]
    data += [f"{k} {' '.join(repr(x) for x in case['v' + s] + case['w' + s])}"
             for k, s in ((1, "i"), (2, "j"))]
    head = ["units lj", "boundary p p p", "newton off",
            "atom_style granular" if lig else "atom_style sphere", "atom_modify map array",
            "communicate single vel yes" if lig else "comm_modify vel yes", "read_data data.txt"]
    tail = [f"timestep {DT!r}", "neighbor 0.1 bin", "compute tq all property/atom tqx tqy tqz",
            "dump d all custom 1 dump.txt id fx fy fz c_tq[1] c_tq[2] c_tq[3]",
            f'dump_modify d format {"" if lig else "line "}"%d{" %.17g" * 6}"', f"run {steps}"]
    return "\n".join(head + pair_lines(scene, flavor) + tail) + "\n", "\n".join(data) + "\n"


def peer_forces(scene, flavor: str, case: dict, work: Path) -> tuple:
    work.mkdir(parents=True, exist_ok=True)
    text, data = peer_input(scene, flavor, case, N_STEPS)
    (work / "in.txt").write_text(text)
    (work / "data.txt").write_text(data)
    exe = ["liggghts"] if flavor == "liggghts" else ["lmp", "-nocite"]
    rc = subprocess.run(exe + ["-in", "in.txt", "-log", "log.txt", "-screen", "none"], cwd=work)
    if rc.returncode != 0:
        raise RuntimeError(f"{flavor} failed, see {work / 'log.txt'}")
    last = (work / "dump.txt").read_text().split("ITEM: ATOMS")[-1].splitlines()[1:]
    rows = {int(w[0]): [float(x) for x in w[1:]] for w in (ln.split() for ln in last) if w}
    return tuple(rows[1][:3]), tuple(rows[1][3:]), tuple(rows[2][3:])


def rel(a, b) -> float:
    scale = max(abs(x) for x in b)
    return max(abs(x - y) for x, y in zip(a, b)) / scale if scale > 0 else max(abs(x) for x in a)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    p.add_argument("--job", type=Path, default=REPO / "jobs" / "hertz-uniaxial.toml")
    p.add_argument("--codes", default="lammps,lammps-granular,liggghts")
    p.add_argument("--work", type=Path, default=Path("/tmp/bench-work/peers-law-check"))
    p.add_argument("--contact-velocity", choices=("pardem", "full"), default="pardem",
                   help="full: evaluate pardem-mpi's law with LAMMPS's contact velocity (spins "
                        "times the full radii) for the LAMMPS flavors, to isolate that difference")
    a = p.parse_args(argv)
    scene = load_scene(a.job.resolve(), 2, 1)
    r_mean = float(scene.job["particles"].get("radius_mean", 1.0))
    print(f"{a.job}: contact law {scene.law}; rolling {scene.resistance('rolling')}; "
          f"{N_STEPS} steps of dt = {DT} with fixed positions and velocities\n")
    print("| peer | case | force on 1 | torque on 1 | torque on 2 |\n|---|---|---:|---:|---:|")
    for flavor in [c.strip() for c in a.codes.split(",") if c.strip()]:
        why = unsupported(scene, flavor)
        if why:
            print(f"| {flavor} | not mapped: {why} | | | |")
            continue
        for k, case in enumerate(cases(r_mean)):
            got = peer_forces(scene, flavor, case, a.work / f"{flavor}-{k}")
            want = pardem_forces(scene, case, a.contact_velocity == "full" and flavor != "liggghts")
            cells = " | ".join(f"{rel(g, w):.1e}" for g, w in zip(got, want))
            print(f"| {flavor} | {case['name']} | {cells} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
