"""Jammed or not, for one minimised state of tools/pardem-jamming (docs/jamming.md), and the bracket
of phi_J re-derived from a record's steps when a decision changes.

A minimisation that ended decides by its energy: E/N above E_JAMMED (O'Hern's threshold) is
jammed. One that reached its iteration cap (after its continuations) has not ended; it is decided
by isostaticity: a jammed periodic packing of N' non-rattlers needs at least d (N' - 1) + 1
contacts (d (N' - 1) degrees of freedom once the d global translations are removed, plus one for a
positive pressure: Goodrich, Liu & Nagel, PRL 109, 095704 (2012)), that is
C* >= Z_iso(N') = 2d (1 - 1/N') + 2/N'. A capped state below that count is floppy, so not jammed:
it is called unjammed, and that decides it. At or above it the energy calls it, as for an ended
one, but it stays undecided (it may still lose contacts)."""
from .jamming_fits import linear_zero

E_JAMMED = 1e-16  # E/N / (kn <r>^2) above this: jammed
FIT_RANGE = 0.0065  # the decompression's default --fit-range (records before 2026-12-23 do not keep theirs)


def z_iso(n_prime, d=3):
    """The least coordination of a jammed periodic packing of n_prime non-rattlers in d dimensions."""
    return 2.0 * d * (1.0 - 1.0 / n_prime) + 2.0 / n_prime if n_prime > 0 else float("inf")


def decide(s, n):
    """Sets s["jammed"], s["decided"], s["decision"] and s["z_iso"] of a minimised state s (keys
    stop, per_particle, c_star, rattlers) of n particles; returns s."""
    s["z_iso"] = z_iso(n - s["rattlers"])
    by_energy = s["per_particle"] > E_JAMMED
    if s["stop"] in ("converged", "unjammed"):
        s.update(jammed=by_energy, decided=True, decision="energy")
    elif s["c_star"] < s["z_iso"]:
        s.update(jammed=False, decided=True, decision="isostaticity")
    else:
        s.update(jammed=by_energy, decided=False, decision="energy (capped)")
    return s


def bracket(steps):
    """(lo, hi): the smallest jammed state and the largest unjammed one below it."""
    jammed = [s for s in steps if s["jammed"]]
    if not jammed:
        return None, None
    hi = min(jammed, key=lambda s: s["volume_fraction"])
    below = [s for s in steps if not s["jammed"] and s["volume_fraction"] < hi["volume_fraction"]]
    return (max(below, key=lambda s: s["volume_fraction"]) if below else None), hi


def redecide(rec):
    """Decides a record's capped steps by isostaticity (records made before the criterion counted
    them jammed by their energy). When a decision changes, the bracket, phi_J, the jammed points'
    phi - phi_J and the linear p(phi) zero follow. Returns the capped steps, as report lines."""
    notes, changed = [], False
    for s in rec["steps"]:
        if s["stop"] in ("converged", "unjammed"):
            continue
        was = s["jammed"]
        decide(s, rec["count"])
        changed |= s["jammed"] != was
        notes.append("seed %d, phi = %.7f: iteration cap (%d evaluations), E/N = %.2g kn <r>^2, C* = %.4f %s "
                     "Z_iso(N' = %d) = %.5f: %s (%s)" % (
                         rec["seed"], s["volume_fraction"], s["evaluations_total"], s["per_particle"], s["c_star"],
                         "<" if s["c_star"] < s["z_iso"] else ">=", rec["count"] - s["rattlers"], s["z_iso"],
                         "jammed" if s["jammed"] else "unjammed", s["decision"]))
    if changed:
        # the compression's points above phi_J are steps too: only the sweep and bisection bracket it
        own = [s for s in rec["steps"] if rec.get("protocol") == "decompression" or "dphi" not in s]
        lo, hi = bracket(own)
        if lo is not None:
            rec["unjammed_below"], rec["jammed_above"] = lo["volume_fraction"], hi["volume_fraction"]
            rec["phi_J"] = 0.5 * (hi["volume_fraction"] + lo["volume_fraction"])
            rec["phi_J_half_bracket"] = 0.5 * (hi["volume_fraction"] - lo["volume_fraction"])
        if rec.get("protocol") == "decompression":
            for s in rec["above"] + [s for s in rec["steps"] if "dphi" in s]:
                s["dphi"] = s["volume_fraction"] - rec["phi_J"]
            fit_range = rec.get("fit_range", FIT_RANGE)
            rec["phi_J_linear_p"] = linear_zero([s for s in rec["above"] if s["volume_fraction"] <=
                                                 rec["jammed_above"] + fit_range])
    if notes:
        notes.append("seed %d: bracket [%.7f, %.7f], phi_J = %.6f" %
                     (rec["seed"], rec["unjammed_below"], rec["jammed_above"], rec["phi_J"]))
    return notes
