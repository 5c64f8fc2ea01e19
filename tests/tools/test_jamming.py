"""tools/pardem-jamming: rattler removal on a network with a known answer (iterative: one particle
is a rattler only after another one is removed), the power-law fit on synthetic data, and the
protocol end to end on a tiny real packing (N = 100: sweep, bisection, points above phi_J), and the
decompression protocol on the same N from the paper job's preparation, resumed after an
interruption inside the preparation, and the report's per-seed exponents on synthetic exact power laws;
the fit with phi_J free, C* - 6 against p and the isostaticity criterion on synthetic data, and the
committed N = 9261 report re-made from its .json.
(ctest tools_jamming: --scratch SCRATCH_DIR --binary PARDEM_MPI)"""
import json
import os
import shutil
import subprocess

import numpy as np
import pytest

from pardem_tools.jamming import fit_power, rattler_free
from pardem_tools.jamming_decide import decide, redecide, z_iso
from pardem_tools.jamming_fits import fit_power_free
from pardem_tools.jamming_report import free_fit_row


def jamming(src, *args, **kw):
    return subprocess.run([os.path.join(src, "tools", "pardem-jamming")] + list(args), stdout=subprocess.PIPE,
                          text=True, **kw)


def test_rattlers_removed_iteratively():
    # K6 (every particle 5 contacts) and a chain hanging on it: 6 has 3 contacts (a rattler), 7 has 4
    # (one to 6) and 8 has 4 (one to 7): 7 is a rattler once 6 is gone, 8 once 7 is.
    pairs = [(i, j) for i in range(6) for j in range(i + 1, 6)]
    pairs += [(6, 0), (6, 1), (6, 7), (7, 8), (7, 0), (7, 1), (8, 0), (8, 1), (8, 2)]
    c_star, rattlers = rattler_free(np.array(pairs), 9)
    assert rattlers == 3, "rattlers removed iteratively: %d (expected 3: particles 6, 7, then 8)" % rattlers
    assert abs(c_star - 5.0) < 1e-12, "C* of the K6 core = %.6f (expected 5)" % c_star
    assert rattler_free(np.zeros((0, 2)), 4) == (0.0, 4), "no contacts: everything is a rattler"


def test_power_law_fit():
    x = np.logspace(-4, -1, 8)
    b, sb, A = fit_power(x, 2.0 * x ** 0.5)
    assert abs(b - 0.5) < 1e-12 and abs(A - 2.0) < 1e-10, "exact power law: b = %.15f, A = %.12f" % (b, A)
    rng = np.random.default_rng(7)
    hits = 0
    for k in range(200):
        b, sb, A = fit_power(x, 2.0 * x ** 0.5 * np.exp(0.05 * rng.standard_normal(len(x))))
        hits += abs(b - 0.5) < 2 * sb
    assert 170 <= hits <= 200, \
        "noisy power law: |b - 0.5| < 2 sigma_b in %d of 200 (t with 6 degrees of freedom: about 181)" % hits


def test_power_law_with_free_phi_j():
    # p = A (phi - phi_J)^alpha over two decades: exact data give the three parameters back; with 2 %
    # log-normal scatter, alpha lies within 2 standard errors and phi_J inside its 68 % profile
    # interval about as often as they should (t with 5 degrees of freedom: 90 % and 68 %).
    phi_j, A, alpha = 0.646, 2.0e4, 1.05
    x = phi_j + np.logspace(-4, -2, 8)
    f = fit_power_free(x, A * (x - phi_j) ** alpha)
    assert abs(f["phi_J"] - phi_j) < 1e-12 and abs(f["alpha"] - alpha) < 1e-9 and abs(f["A"] / A - 1) < 1e-8, \
        "exact: phi_J %.12f, alpha %.12f, A %.6f" % (f["phi_J"], f["alpha"], f["A"])
    rng = np.random.default_rng(3)
    in_alpha = in_phi = 0
    for k in range(200):
        f = fit_power_free(x, A * (x - phi_j) ** alpha * np.exp(0.02 * rng.standard_normal(len(x))))
        in_alpha += abs(f["alpha"] - alpha) < 2 * f["alpha_se"]
        in_phi += f["phi_J_interval"][0] <= phi_j <= f["phi_J_interval"][1]
    assert 165 <= in_alpha <= 195 and 115 <= in_phi <= 155, \
        "noisy: alpha within 2 se in %d of 200 (about 180), phi_J in its interval in %d (about 136)" % (
            in_alpha, in_phi)


def test_c_star_against_p():
    # C* - 6 = K p^gamma needs no phi_J: a synthetic seed with p = A dphi, C* - 6 = B dphi^(1/2) gives
    # gamma = 1/2 and K = B / sqrt(A), and its free fits give phi_J, alpha = 1 and beta = 1/2 back
    phi_j, A, B = 0.646, 2.0e4, 9.0
    dphi = np.array([8e-5, 2e-4, 5e-4, 1.5e-3, 4e-3, 9e-3])
    above = [{"volume_fraction": phi_j + d, "pressure": A * d, "c_star": 6 + B * d ** 0.5, "stop": "converged",
              "jammed": True, "dphi": d} for d in dphi]
    rec = {"seed": 1, "steps": [], "above": above}
    q = free_fit_row(rec)
    assert abs(q["gamma"] - 0.5) < 1e-10 and abs(q["K"] - B / A ** 0.5) < 1e-10, \
        "gamma %.12f, K %.9f" % (q["gamma"], q["K"])
    assert abs(q["p"]["phi_J"] - phi_j) < 1e-10 and abs(q["p"]["alpha"] - 1) < 1e-8 \
        and abs(q["c_star"]["alpha"] - 0.5) < 1e-8, "free fits: %s" % q


def capped(c_star, rattlers, per_particle=2e-11):
    return {"stop": "max_iterations", "c_star": c_star, "rattlers": rattlers, "per_particle": per_particle}


def test_isostaticity_decides_a_capped_step():
    # Z_iso(N') = 6 (1 - 1/N') + 2/N': N' = 1000 non-rattlers need 2998 contacts (C* >= 5.996)
    assert abs(z_iso(1000) - 5.996) < 1e-12 and z_iso(0) == float("inf"), "Z_iso"
    below, above = decide(capped(5.995, 261), 1261), decide(capped(5.997, 261), 1261)
    assert not below["jammed"] and below["decided"] and below["decision"] == "isostaticity", \
        "capped below Z_iso: unjammed, decided (%s)" % below
    assert above["jammed"] and not above["decided"], "capped at or above Z_iso with E/N > 1e-16: jammed, undecided"
    assert not decide(capped(5.997, 261, 1e-18), 1261)["jammed"], "capped above Z_iso, no energy: unjammed"
    ended = decide(dict(capped(5.9, 261), stop="converged"), 1261)
    assert ended["jammed"] and ended["decided"] and ended["decision"] == "energy", \
        "a converged step: the energy decides"
    # a decompression record whose last bisection step was capped below Z_iso: it moves the bracket up
    def step(phi, **kw):
        return dict({"volume_fraction": phi, "stop": "converged", "jammed": True, "decided": True, "per_particle": 1e-8,
                     "c_star": 6.05, "rattlers": 261, "pressure": 2e4 * (phi - 0.6455), "evaluations_total": 100}, **kw)
    unjammed = dict(stop="unjammed", jammed=False, per_particle=0, c_star=0, rattlers=1261)
    steps = [step(0.650), step(0.647), step(0.645, **unjammed), step(0.646), step(0.6455, **capped(5.995, 261))]
    rec = {"seed": 9, "count": 1261, "protocol": "decompression", "steps": steps, "phi_J": 0.64525,
           "unjammed_below": 0.645, "jammed_above": 0.6455,
           "above": [dict(s) for s in steps if s["stop"] == "converged"]}
    notes = redecide(rec)
    assert (rec["unjammed_below"], rec["jammed_above"]) == (0.6455, 0.646) and abs(rec["phi_J"] - 0.64575) < 1e-12, \
        "re-decided bracket [%s, %s]" % (rec["unjammed_below"], rec["jammed_above"])
    assert abs(rec["above"][-1]["dphi"] - 2.5e-4) < 1e-12 and len(notes) == 2 and "isostaticity" in notes[0], notes


def test_committed_report_from_its_json(src, scratch):
    # the committed N = 9261 report is re-made from its own .json, byte for byte, with seed 2020's capped
    # step decided by isostaticity
    committed = os.path.join(src, "tools", "bench", "results", "jamming-decompress-n9261")
    os.makedirs(scratch, exist_ok=True)
    out = os.path.join(scratch, "from-json.md")
    r = jamming(src, "report", "--from-json", committed + ".json", "-o", out)
    assert r.returncode == 0 and "seed 2020, phi = 0.6460938" in r.stdout and "unjammed (isostaticity)" in r.stdout, \
        "seed 2020's capped step decided by isostaticity"
    with open(out) as a, open(committed + ".md") as b:
        assert a.read() == b.read(), "the committed .md is what report --from-json makes of the committed .json"


@pytest.fixture(scope="module")
def compression(src, scratch, binary):
    """The protocol on N = 100 (1 rank): coarse steps, bisection to 2e-3, two points above phi_J."""
    out = os.path.join(scratch, "seed-3")
    shutil.rmtree(out, ignore_errors=True)
    r = jamming(src, "run", "--seed", "3", "--count", "100", "--out", out, "--resolution", "2e-3", "--dphi", "1e-2",
                "1e-1", "--nice", "0", "--binary", binary, "--force-tolerance", "1e-8", stderr=subprocess.STDOUT)
    print(r.stdout)
    assert r.returncode == 0, "tools/pardem-jamming run exits 0"
    with open(os.path.join(out, "jamming.json")) as f:
        return out, json.load(f)


def test_compression_protocol(compression, src, scratch):
    out, rec = compression
    lo, hi = rec["unjammed_below"], rec["jammed_above"]
    assert 0 < hi - lo <= 2e-3 and lo < rec["phi_J"] < hi, "bracket [%.5f, %.5f] around phi_J" % (lo, hi)
    assert 0.55 < rec["phi_J"] < 0.72, "phi_J = %.4f of a random N = 100 packing is plausible" % rec["phi_J"]
    steps = rec["steps"]
    assert all(s["decided"] for s in steps), "every sweep and bisection step ended (converged or unjammed)"
    assert all((s["per_particle"] > 1e-16) == s["jammed"] for s in steps if s["decision"] == "energy"), \
        "jammed <=> E/N > 1e-16 kn r^2 (steps that ended)"
    assert all(s["pressure"] < 1e-3 * min(a["pressure"] for a in rec["above"]) for s in steps if not s["jammed"]), \
        "unjammed states carry (almost) no pressure"
    above = rec["above"]
    assert len(above) == 2 and all(s["stop"] == "converged" and s["residual"] < 1e-8 for s in above), \
        "points above phi_J are at force balance"
    assert above[1]["pressure"] > above[0]["pressure"] > 0, "p grows with phi above phi_J"
    assert all(s["c_star"] >= 6.0 for s in above), \
        "C* >= 6 (isostatic or more) above phi_J: %s" % [round(s["c_star"], 3) for s in above]
    rep = jamming(src, "report", out, "-o", os.path.join(scratch, "report.md"))
    assert rep.returncode == 0 and "phi_J = " in rep.stdout, "report over the seed"


@pytest.fixture(scope="module")
def decompression(src, scratch, binary):
    """The paper job's preparation (v = 0.66) of N = 100, decompressed in coarse steps until it
    unjams, bisection to 4e-3 from the jammed end: (its folder, record, command)."""
    down = os.path.join(scratch, "decompress-3")
    shutil.rmtree(down, ignore_errors=True)
    cmd = ["decompress", "--seed", "3", "--count", "100", "--out", down,
           "--phi", "0.65", "0.64", "0.63", "0.62", "0.60", "0.58", "0.55", "0.50", "--resolution", "4e-3",
           "--fit-range", "0.05", "--nice", "0", "--binary", binary]
    r = jamming(src, *cmd, stderr=subprocess.STDOUT)
    print(r.stdout)
    assert r.returncode == 0, "tools/pardem-jamming decompress exits 0"
    with open(os.path.join(down, "jamming.json")) as f:
        return down, json.load(f), cmd


def test_decompression_protocol(decompression):
    _, rec, _ = decompression
    lo, hi = rec["unjammed_below"], rec["jammed_above"]
    assert rec["protocol"] == "decompression" and 0 < hi - lo <= 4e-3 and lo < rec["phi_J"] < hi, \
        "decompression bracket [%.5f, %.5f] around phi_J" % (lo, hi)
    steps = rec["steps"]
    assert abs(steps[0]["volume_fraction"] - 0.65) < 1e-9 and steps[0]["jammed"], \
        "the v = 0.66 packing is still jammed at 0.65"
    assert all((s["per_particle"] > 1e-16) == s["jammed"] for s in steps if s["decision"] == "energy"), \
        "jammed <=> E/N > 1e-16 kn r^2 (decompression, steps that ended)"
    above = sorted(rec["above"], key=lambda s: s["volume_fraction"])
    assert all(s["dphi"] > 0 for s in above) and len(above) >= 2, "every jammed point lies above phi_J"
    assert all(a["pressure"] < b["pressure"] for a, b in zip(above, above[1:])), \
        "p falls as the packing is decompressed"
    e = rec["phi_J_linear_p"]
    if e is not None:
        assert abs(e["phi_J"] - rec["phi_J"]) < 0.03 and e["slope"] > 0, \
            "the zero of the linear p(phi) fit %.4f is near the bracket's %.4f" % (e["phi_J"], rec["phi_J"])


def test_report_keeps_the_protocols_apart(compression, decompression, src):
    rep = jamming(src, "report", compression[0], decompression[0])
    assert rep.returncode == 0 and "compression protocol" in rep.stdout and "decompression protocol" in rep.stdout, \
        "the report keeps the two protocols apart"


def test_report_per_seed_exponents(decompression, src, scratch):
    # two records whose jammed points follow exact power laws (alpha = 1, beta = 1/2, different
    # prefactors) give exactly those, with zero spread
    _, rec, _ = decompression
    synthetic = []
    for k, (A, B) in enumerate([(2.0e3, 7.0), (3.0e3, 9.0)]):
        fake = json.loads(json.dumps(rec))
        fake["seed"] = 100 + k
        fake["above"] = [dict(fake["above"][0], dphi=x, pressure=A * x, c_star=6.0 + B * x ** 0.5, stop="converged",
                              jammed=True, volume_fraction=rec["phi_J"] + x) for x in (1e-4, 1e-3, 1e-2, 1e-1)]
        d = os.path.join(scratch, "synthetic-%d" % k)
        os.makedirs(d, exist_ok=True)
        with open(os.path.join(d, "jamming.json"), "w") as f:
            json.dump(fake, f)
        synthetic.append(d)
    rep = jamming(src, "report", *synthetic, "-o", os.path.join(scratch, "synthetic.md"))
    with open(os.path.join(scratch, "synthetic.json")) as f:
        per_seed = json.load(f)["protocols"]["decompression"]["fits"].get("per_seed", {})
    assert rep.returncode == 0 and abs(per_seed.get("alpha_mean", 0) - 1.0) < 1e-9 \
        and abs(per_seed.get("beta_mean", 0) - 0.5) < 1e-9 and per_seed.get("alpha_se", 1) < 1e-9, \
        "per-seed exponents of exact power laws: alpha %s, beta %s" % (per_seed.get("alpha"), per_seed.get("beta"))


def test_interrupted_preparation_resumes(decompression, src):
    # A decompression stopped inside its preparation (a session ended) resumes from the preparation's
    # newest checkpoint: the same prepared packing, bit for bit, and the same phi_J. (Last: it
    # writes the decompression's folder again.)
    down, rec, cmd = decompression
    whole = down + "-whole-prepare"
    shutil.rmtree(whole, ignore_errors=True)
    shutil.copytree(os.path.join(down, "prepare"), whole)
    for name in ("checkpoint-minimize.h5", "checkpoint-relax.h5", "minimize-minimize.csv", "minimize-minimize.json"):
        os.remove(os.path.join(down, "prepare", name))
    os.remove(os.path.join(down, "jamming.json"))
    r2 = jamming(src, *cmd, stderr=subprocess.STDOUT)
    print(r2.stdout)
    assert r2.returncode == 0 and "resuming prepare from checkpoint-compress.h5" in r2.stdout, \
        "an interrupted preparation resumes from its newest checkpoint"
    same = subprocess.run([os.path.join(src, "tools", "compare-outputs"), whole, os.path.join(down, "prepare"),
                           "--ignore", "minimize-*"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    print(same.stdout[-2000:])
    assert same.returncode == 0, "the resumed preparation is bitwise the uninterrupted one (checkpoints, time series)"
    with open(os.path.join(down, "jamming.json")) as f:
        assert json.load(f)["phi_J"] == rec["phi_J"], "and phi_J is the same"
