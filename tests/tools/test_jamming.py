"""tools/pardem-jamming: rattler removal on a network with a known answer (iterative: one particle
is a rattler only after another one is removed), the power-law fit on synthetic data, and the
protocol end to end on a tiny real packing (N = 100: sweep, bisection, points above phi_J), and the
decompression protocol on the same N from the paper job's preparation, resumed after an
interruption inside the preparation, and the report's per-seed exponents on synthetic exact power laws.
(ctest tools_jamming: --scratch SCRATCH_DIR --binary PARDEM_MPI)"""
import json
import os
import shutil
import subprocess

import numpy as np
import pytest

from pardem_tools.jamming import fit_power, rattler_free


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
    assert all((s["per_particle"] > 1e-16) == s["jammed"] for s in steps), "jammed <=> E/N > 1e-16 kn r^2"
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
    assert all((s["per_particle"] > 1e-16) == s["jammed"] for s in steps), \
        "jammed <=> E/N > 1e-16 kn r^2 (decompression)"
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
