"""peers.py's contact laws: the base job's [contact] in each peer's syntax, what a peer cannot do
(refused with the reason), and the report's notes on the mapping. tools/bench/README.md, "The
scene and how each code's parameters map", gives the formulas and the sources; peers_law_check.py
measures the forces of two spheres in each peer against pardem-mpi's formulas.

Flavors: "lammps" (pair gran/hooke/history), "lammps-granular" (pair granular), "liggghts"
(pair gran). Laws: "linear" and "hertz_mindlin" (docs/physics.md), with or without rolling
resistance (contact.rolling_*); torsion resistance is refused for every peer."""
from __future__ import annotations

import math

from peers_scene import Scene

# LAMMPS 29 Sep 2021, pair granular, damping tsuji: eta_n = alpha(e) sqrt(m_eff k_n), k_n = (4/3) E*
# a, a = sqrt(R* delta), alpha the fitted polynomial of its coeff() (no sqrt(2) factor yet: later
# versions multiply alpha by sqrt(2) and add `damping coeff_restitution`).
TSUJI_POLY = (1.2728, -4.2783, 11.087, -22.348, 27.467, -18.022, 4.8218)


def tsuji_alpha(cor: float) -> float:
    """LAMMPS's alpha(e) of `damping tsuji` (decreasing on [0, 1], from 1.2728 to 0.0003)."""
    return sum(c * cor ** k for k, c in enumerate(TSUJI_POLY))


def tsuji_input(alpha: float) -> float:
    """The 'restitution' to give LAMMPS's `damping tsuji` so that its alpha is `alpha`
    (bisection to the last bit on [0, 1]); ValueError outside alpha's range."""
    if not tsuji_alpha(1.0) <= alpha <= tsuji_alpha(0.0):
        raise ValueError(f"alpha = {alpha:.6g} is outside [{tsuji_alpha(1.0):.4g}, "
                         f"{tsuji_alpha(0.0):.4g}], the range of LAMMPS's tsuji polynomial")
    lo, hi = 0.0, 1.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        lo, hi = (mid, hi) if tsuji_alpha(mid) > alpha else (lo, mid)
    return lo if abs(tsuji_alpha(lo) - alpha) <= abs(tsuji_alpha(hi) - alpha) else hi


def hertz_lammps(scene: Scene) -> dict:
    """pair granular's numbers for pardem-mpi's Hertz-Mindlin law: pardem's gamma_n =
    -2 sqrt(5/6) beta sqrt(S_n m*) with S_n = 2 E* a is LAMMPS's tsuji eta_n = alpha sqrt(m* (4/3)
    E* a) for alpha = -sqrt(5) beta; gamma_t / gamma_n = sqrt(S_t / S_n) = sqrt(2 (1 - nu) /
    (2 - nu)) = x_gamma_t. No damping (e = 1): damping velocity with eta_n0 = 0."""
    h = scene.hertz()
    alpha = -math.sqrt(5.0) * h["beta"]
    xgt = math.sqrt(2.0 * (1.0 - h["nu"]) / (2.0 - h["nu"]))
    if alpha == 0.0:
        return {"damping": "velocity", "coeff": 0.0, "alpha": 0.0, "x_gamma_t": xgt}
    return {"damping": "tsuji", "coeff": tsuji_input(alpha), "alpha": alpha, "x_gamma_t": xgt}


def epsd3_liggghts(scene: Scene) -> dict:
    """LIGGGHTS rolling_friction epsd3 for pardem's rolling law with the linear kn: its torque
    spring k_R = c kn mu_r^2 R*^2 equals pardem's k_r R*^2 for c = k_r / (kn mu_r^2) (every pair);
    its dashpot eta_r 2 sqrt(I_r k_R), I_r = 1.4 m_i a_i^2 m_j a_j^2 / (m_i a_i^2 + m_j a_j^2),
    equals pardem's gamma_r R*^2 for the mean pair (both radii radius_mean) only."""
    roll = scene.resistance("rolling")
    kn = float(scene.contact["kn"])
    a = float(scene.job["particles"].get("radius_mean", 1.0))
    m = scene.density * 4.0 / 3.0 * math.pi * a ** 3
    r_eff, i_r = a / 2.0, 1.4 * (m * a * a) / 2.0
    k_torque = roll["k"] * r_eff ** 2
    eta = roll["gamma"] * r_eff ** 2 / (2.0 * math.sqrt(i_r * k_torque)) if roll["k"] > 0 else 0.0
    return {"stiffness": roll["k"] / (kn * roll["mu"] ** 2), "viscous": eta, "mu": roll["mu"]}


def unsupported(scene: Scene, flavor: str) -> str:
    """'' if the peer can run the base job's contact law, else why not."""
    hertz, roll = scene.law == "hertz_mindlin", scene.resistance("rolling")
    if scene.resistance("torsion"):
        return ("torsion resistance (contact.torsion_*) has no counterpart with pardem-mpi's R* "
                "factors: LAMMPS `twisting sds` gives the torque -k theta - gamma omega limited by "
                "mu F_n (pardem-mpi: k_o R*^2, gamma_o R*^2, mu_o R*), LIGGGHTS has none of its own")
    if flavor == "lammps":
        if hertz:
            return ('gran/hooke/history is the linear law only (gran/hertz/history damps with '
                    'm_eff sqrt(R* delta), not Tsuji\'s sqrt(S_n m*)): for contact.model = '
                    '"hertz_mindlin" use lammps-granular or liggghts')
        if roll:
            return ("gran/hooke/history has no rolling resistance: use lammps-granular "
                    "(rolling sds)")
        return ""
    if flavor == "lammps-granular":
        c = scene.contact
        if not hertz and float(c.get("gamma_n", 0.0)) == 0.0 and float(c.get("gamma_t", 0.0)) > 0:
            return "pair granular's tangential damping is x_gamma_t eta_n: gamma_t > 0 needs gamma_n > 0"
        if hertz:
            try:
                hertz_lammps(scene)
            except ValueError as exc:
                return f"restitution {scene.hertz()['e']} cannot be given to `damping tsuji`: {exc}"
        return ""
    if flavor == "liggghts" and roll and roll["mu"] > 0:
        if hertz:
            return ("LIGGGHTS's rolling models scale with the normal stiffness (epsd3: c k_n "
                    "mu_r^2 R*^2), which varies with the overlap in Hertz's law: rolling "
                    "resistance with hertz_mindlin is not mapped")
        if roll["k"] <= 0:
            return "epsd3 needs a rolling stiffness > 0"
    return ""


def pair_lines(scene: Scene, flavor: str) -> list[str]:
    """The contact law in each code's syntax (README: 'The scene and how each code's parameters
    map'); ValueError if the code cannot run it (unsupported())."""
    why = unsupported(scene, flavor)
    if why:
        raise ValueError(f"{flavor}: {why}")
    if flavor == "lammps":
        return gran_hooke_lines(scene)
    if flavor == "lammps-granular":
        return granular_lines(scene)
    if flavor == "liggghts":
        return liggghts_lines(scene)
    raise ValueError(flavor)


def gran_hooke_lines(scene: Scene) -> list[str]:
    """gran/hooke/history's dampings are mass-scaled (force = m_eff gamma v): exact for the mean
    pair only. dampflag 1 = tangential damping on."""
    c = scene.contact
    kn, kt = float(c["kn"]), float(c.get("kt", 0.0))
    gn, gt, mu = float(c.get("gamma_n", 0.0)), float(c.get("gamma_t", 0.0)), float(c.get("mu", 0.0))
    meff = scene.m_eff_mean()
    return [f"# gamma_n, gamma_t = pardem-mpi's {gn:g}, {gt:g} divided by m_eff = {meff:.6g} "
            "(the mean pair, r = radius_mean)",
            f"pair_style gran/hooke/history {kn!r} {kt!r} {gn / meff!r} {gt / meff!r} {mu!r} 1",
            "pair_coeff * *"]


def granular_lines(scene: Scene) -> list[str]:
    """pair granular. Linear: hooke with 'damping velocity' (absolute eta_n; the tangential one is
    x_gamma_t eta_n), exact for every pair. Hertz-Mindlin: hertz/material, tangential mindlin with
    k_t NULL (8 G* a), damping tsuji with the input that gives pardem's coefficient (hertz_lammps),
    exact for every pair. Rolling: rolling sds k_r gamma_r mu_r (pardem's Luding law), exact."""
    c = scene.contact
    mu = float(c.get("mu", 0.0))
    lines = ["pair_style granular"]
    if scene.law == "hertz_mindlin":
        h, d = scene.hertz(), hertz_lammps(scene)
        lines.append(f"# e = {h['e']!r}: alpha = -sqrt(5) beta = {d['alpha']!r}, given to damping "
                     f"{d['damping']} as {d['coeff']!r}; x_gamma_t = sqrt(2 (1 - nu) / (2 - nu))")
        law = (f"hertz/material {h['E']!r} {d['coeff']!r} {h['nu']!r} tangential mindlin NULL "
               f"{d['x_gamma_t']!r} {mu!r} damping {d['damping']}")
    else:
        kn, kt = float(c["kn"]), float(c.get("kt", 0.0))
        gn, gt = float(c.get("gamma_n", 0.0)), float(c.get("gamma_t", 0.0))
        xgt = gt / gn if gn > 0 else 0.0
        law = f"hooke {kn!r} {gn!r} tangential linear_history {kt!r} {xgt!r} {mu!r} damping velocity"
    roll = scene.resistance("rolling")
    if roll:
        law += f" rolling sds {roll['k']!r} {roll['gamma']!r} {roll['mu']!r}"
    return lines + [f"pair_coeff * * {law}"]


def liggghts_lines(scene: Scene) -> list[str]:
    """LIGGGHTS 3.8 pair gran. Linear: hooke/stiffness with absolute_damping on (force = gamma v),
    exact. Hertz-Mindlin: model hertz from youngsModulus, poissonsRatio, coefficientRestitution:
    pardem's law is LIGGGHTS's (its E*, G*, beta, S_n, S_t, gamma_n, gamma_t). Rolling (linear law
    only): rolling_friction epsd3 (epsd3_liggghts)."""
    c = scene.contact
    mu = float(c.get("mu", 0.0))
    if scene.law == "hertz_mindlin":
        h = scene.hertz()
        lines = [f"fix m1 all property/global youngsModulus peratomtype {h['E']!r}",
                 f"fix m2 all property/global poissonsRatio peratomtype {h['nu']!r}",
                 f"fix m3 all property/global coefficientRestitution peratomtypepair 1 {h['e']!r}",
                 f"fix m4 all property/global coefficientFriction peratomtypepair 1 {mu!r}"]
        style = "gran model hertz tangential history"
        keys = "tangential_damping on"
    else:
        kn, kt = float(c["kn"]), float(c.get("kt", 0.0))
        gn, gt = float(c.get("gamma_n", 0.0)), float(c.get("gamma_t", 0.0))
        lines = [f"fix m1 all property/global kn peratomtypepair 1 {kn!r}",
                 f"fix m2 all property/global kt peratomtypepair 1 {kt!r}",
                 f"fix m3 all property/global gamman_abs peratomtypepair 1 {gn!r}",
                 f"fix m4 all property/global gammat_abs peratomtypepair 1 {gt!r}",
                 f"fix m5 all property/global coefficientFriction peratomtypepair 1 {mu!r}"]
        style = "gran model hooke/stiffness tangential history"
        keys = "absolute_damping on tangential_damping on"
    roll = scene.resistance("rolling")
    if roll and roll["mu"] > 0:  # mu_r = 0: no rolling torque in pardem-mpi either
        r = epsd3_liggghts(scene)
        lines += [f"fix r1 all property/global coefficientRollingFriction peratomtypepair 1 {r['mu']!r}",
                  f"fix r2 all property/global rollingStiffness scalar {r['stiffness']!r}",
                  f"fix r3 all property/global coefficientRollingViscousDamping peratomtypepair 1 "
                  f"{r['viscous']!r}"]
        style += " rolling_friction epsd3"
    return lines + [f"pair_style {style} {keys}", "pair_coeff * *"]


def law_label(flavor: str, scene: Scene) -> str:
    """The code's name in the report, with the pair style that runs the base job's law."""
    roll = scene.resistance("rolling")
    if flavor == "lammps":
        return "LAMMPS gran/hooke/history"
    if flavor == "lammps-granular":
        base = ("LAMMPS granular (hertz/material, mindlin, tsuji)" if scene.law == "hertz_mindlin"
                else "LAMMPS granular (hooke, absolute damping)")
        return base + (" + rolling sds" if roll else "")
    base = "LIGGGHTS hertz" if scene.law == "hertz_mindlin" else "LIGGGHTS hooke/stiffness"
    return base + (" + rolling epsd3" if roll and roll["mu"] > 0 else "")


def law_notes(scene: Scene, flavors: list[str]) -> list[str]:
    """The report's lines on the contact law and how it maps to the peers that ran."""
    c, notes = scene.contact, []
    mu = c.get("mu", 0)
    if scene.law == "hertz_mindlin":
        h = scene.hertz()
        notes.append(f"contacts: Hertz-Mindlin, E = {h['E']:g}, nu = {h['nu']:g}, e = {h['e']:g} "
                     f"(E* = {h['e_star']:.6g}, G* = {h['g_star']:.6g}, beta = {h['beta']:.6g}), "
                     f"mu = {mu}; density {scene.density}")
    else:
        notes.append(f"contacts: kn = {c['kn']}, kt = {c.get('kt', 0)}, gamma_n = "
                     f"{c.get('gamma_n', 0)}, gamma_t = {c.get('gamma_t', 0)} (force = -gamma v), "
                     f"mu = {mu}; density {scene.density}")
    roll = scene.resistance("rolling")
    if roll:
        notes.append(f"rolling resistance: k_r = {roll['k']:g}, gamma_r = {roll['gamma']:g}, "
                     f"mu_r = {roll['mu']:g} (Luding 2008; LAMMPS: rolling sds, the same law)")
    if "lammps" in flavors:
        meff = scene.m_eff_mean()
        notes.append(f"LAMMPS gran/hooke/history: its dampings are mass-scaled (force = m_eff "
                     f"gamma v): gamma_n, gamma_t = {float(c.get('gamma_n', 0)) / meff:.6g}, "
                     f"{float(c.get('gamma_t', 0)) / meff:.6g} = pardem-mpi's / m_eff, m_eff = "
                     f"{meff:.6g} of two spheres of radius "
                     f"{scene.job['particles'].get('radius_mean', 1.0)}: exact for that pair only")
    if "lammps-granular" in flavors and scene.law == "hertz_mindlin":
        h, d = scene.hertz(), hertz_lammps(scene)
        notes.append(f"LAMMPS pair granular: hertz/material, tangential mindlin NULL (k_t = 8 G* a), "
                     f"damping {d['damping']} given {d['coeff']!r} (alpha = {d['alpha']:.6g} = "
                     f"-sqrt(5) beta, not the job's e: LAMMPS 2021's polynomial alpha(e) gives "
                     f"{tsuji_alpha(h['e']):.6g}), x_gamma_t = {d['x_gamma_t']:.6g}: pardem-mpi's "
                     "forces for every pair")
    elif "lammps-granular" in flavors:
        notes.append("LAMMPS pair granular: hooke with damping velocity takes pardem-mpi's "
                     "absolute dampings as they are")
    if "liggghts" in flavors:
        notes.append("LIGGGHTS: " + ("model hertz from E, nu, e: pardem-mpi's law (the LIGGGHTS "
                                     "form)" if scene.law == "hertz_mindlin" else
                                     "hooke/stiffness with absolute_damping on: pardem-mpi's law")
                     + "; sliding: the elastic part alone is limited, without the dashpot")
        if roll and roll["mu"] > 0:
            r = epsd3_liggghts(scene)
            notes.append(f"LIGGGHTS rolling_friction epsd3: rollingStiffness = "
                         f"{r['stiffness']:.6g} (k_R = k_r R*^2, exact), rolling viscous damping "
                         f"{r['viscous']:.6g} (pardem-mpi's gamma_r R*^2 for the mean pair only; "
                         "none at the limit), the torque history is not turned with the contact")
    return notes
