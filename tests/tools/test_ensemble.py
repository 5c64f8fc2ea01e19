"""tools/pardem-ensemble on a miniature real campaign (tests/tools/ensemble-campaign.toml: N = 600,
two series, three seeds, on 1 MPI rank, one realization again on 2):
- a part runs its seeds into <work>/run/<series>/particles.seed=<seed>/ and writes one record per
  realization and the series summary; running the whole series afterwards skips finished seeds;
- a realization stopped by SIGUSR1 (checkpoint, exit 75) resumes from its checkpoint, and its
  record equals that of the same seed run in one piece on 2 ranks (restart and rank independence);
- the records hold physics: v0 = 0.66, fractions summing to 1, |signed axial stress| <= S_dev
  everywhere and above 0.8 S_dev at tau = 0.5, a lateral turn of the stress on unloading, the
  90 %-of-max strain below the strain of the maximum;
- a branch series starts from its source series' relaxed packing of the same seed (and refuses
  until that exists);
- the report replaces the claim table between its markers, with "undecided" verdicts for n = 3,
  paired differences on the three common seeds, the control's paired table, the claim set's table
  (the branch series standing for mu = 0.1), and writes the figures.
(ctest tools_ensemble: --scratch SCRATCH_DIR --binary PARDEM_MPI; each step below needs the ones
before it, which the module's fixtures run once, in order)"""
import json
import os
import shutil
import signal
import subprocess
import time

import pytest


@pytest.fixture(scope="module")
def work(scratch):
    w = os.path.join(scratch, "ensemble")
    shutil.rmtree(w, ignore_errors=True)
    os.makedirs(w)
    return w


@pytest.fixture(scope="module")
def ens(src, work, binary, tool):
    """ens(*args, wdir=work, check=True): tools/pardem-ensemble --config (the test campaign) --work wdir ARGS."""
    cfg = os.path.join(src, "tests", "tools", "ensemble-campaign.toml")
    env = dict(os.environ, PARDEM_BIN=binary)

    def run(*args, wdir=work, check=True):
        return tool("pardem-ensemble", "--config", cfg, "--work", wdir, *args, env=env, check=check, tail=2500)
    run.cmd = ["/usr/bin/python3", os.path.join(src, "tools", "pardem-ensemble"), "--config", cfg, "--work", work]
    run.env = env
    return run


def rec(work, series, seed):
    with open(os.path.join(work, "records", series, "seed%d.json" % seed)) as f:
        return json.load(f)


@pytest.fixture(scope="module")
def mu01(ens, work):
    """Series mu0.1: a part (seeds 11-12), then the whole series; the second run's result."""
    ens("run", "--series", "mu0.1", "--seeds", "11-12", "--nice", "0")
    assert os.path.isdir(os.path.join(work, "run", "mu0.1", "particles.seed=11"))
    first = open(os.path.join(work, "records", "mu0.1", "seed11.json")).read()
    return first, ens("run", "--series", "mu0.1", "--nice", "0")


def test_parts_skip_finished_seeds(mu01, work):
    first, r = mu01
    assert "[mu0.1 seed 13] starting" in r.stdout and "seed 11] starting" not in r.stdout, r.stdout
    assert open(os.path.join(work, "records", "mu0.1", "seed11.json")).read() == first
    assert os.path.exists(os.path.join(work, "mu0.1.md"))


def test_status(mu01, ens, work):
    # status counts the records and estimates the rest from their median wall time
    walls = sorted(rec(work, "mu0.1", sd)["wall_minutes"] for sd in (11, 12, 13))
    r = ens("status")
    assert "mu0.1           3 of 3 records [11, 12, 13]" in r.stdout, r.stdout
    left = 3 * 3 - 3   # three series of three seeds, three records so far
    assert "%d realizations remain: about %.0f min of one core at the records' median %.1f min each" % (
        left, walls[1] * left, walls[1]) in r.stdout, r.stdout


@pytest.fixture(scope="module")
def mu001(mu01, ens, work):
    """Series mu0.01: seed 11 interrupted by SIGUSR1 through mpirun (checkpoint, exit 75), sent
    while the run is held after step 4000 (PARDEM_TEST_HOLD, in the compression: it stops after
    step 4001 whatever the machine's speed), then the series resumed; seed 11 again in one piece on
    2 ranks in WORK/two-ranks."""
    cmd = ens.cmd + ["run", "--series", "mu0.01", "--seeds", "11", "--nice", "0"]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env=dict(ens.env, PARDEM_TEST_HOLD="4000"))
    log = os.path.join(work, "run", "mu0.01", "particles.seed=11.log")
    for _ in range(6000):   # a bound for a failure only: the hold waits for the signal
        if p.poll() is not None or (os.path.exists(log) and "test hold: holding after step 4000" in open(log).read()):
            break
        time.sleep(0.1)
    assert p.poll() is None, "the run ended before its hold at step 4000"
    children = open("/proc/%d/task/%d/children" % (p.pid, p.pid)).read().split()
    assert children, "no mpirun below the driver"
    os.kill(int(children[0]), signal.SIGUSR1)
    out, err = p.communicate()
    print(out, err)
    assert p.returncode != 0 and "status 75" in err, (p.returncode, err)
    assert "stopped by signal 10 (SIGUSR1) at step 4001" in open(log).read()
    resumed = ens("run", "--series", "mu0.01", "--nice", "0")
    two = os.path.join(work, "two-ranks")
    ens("run", "--series", "mu0.01", "--seeds", "11", "--ranks", "2", "--nice", "0", wdir=two)
    return resumed, two


def test_interrupted_run_resumes_bitwise(mu001, work):
    r, two = mu001
    assert "[mu0.01 seed 11] resuming from checkpoint-step000000004001.h5" in r.stdout, r.stdout
    a, b = rec(work, "mu0.01", 11), rec(two, "mu0.01", 11)
    assert a["curves"] == b["curves"] and a["scalars"] == b["scalars"], "resumed 1-rank run differs from the 2-rank run"


def test_records_hold_physics(mu001, work):
    for series in ("mu0.1", "mu0.01"):
        for seed in (11, 12, 13):
            x = rec(work, series, seed)
            s, c = x["scalars"], x["curves"]
            assert x["N"] == 600 and abs(x["mu"] - float(series[2:])) < 1e-12 and x["seed"] == seed
            assert abs(s["v0"] - 0.66) < 0.005, s["v0"]
            tot = [sum(c[k][i] for k in ("phi_wsl", "phi_ssl", "phi_wst", "phi_sst")) for i in range(0, 201, 10)]
            assert all(abs(t - 1) < 1e-9 for t in tot), tot
            # |q| <= sqrt(3 J2) for q = s_zz - (s_xx + s_yy)/2 (equal for axisymmetric tensors), and the
            # loading is dominantly axial at tau = 0.5
            assert all(abs(q) <= sd * (1 + 1e-12) for q, sd in zip(c["stress_axial"], c["s_dev"])), series
            i = 100   # tau = 0.5
            assert c["stress_axial"][i] > 0.8 * c["s_dev"][i], (c["stress_axial"][i], c["s_dev"][i])
            assert c["stress_axial"][i] > 0.05 and s["stress_axial_tau1"] < 0
            assert 0.5 < s["stress_axial_cross_tau"] < 1.0 and s["stress_axial_cross_after_reversal"] > 0
            assert s["s_dev_peak90_strain"] <= s["s_dev_peak_strain"] and s["f_dev_peak90_strain"] <= s["f_dev_peak_strain"]
            assert 0 < s["sliding_mean_cycle"] < 1 and set(x["intermittency"]) >= {"phi_wsl", "e_kin"}
            assert x["seed"] == seed and x["run"].endswith("particles.seed=%d" % seed)
        assert len({json.dumps(rec(work, series, sd)["scalars"]["s_dev_peak"]) for sd in (11, 12, 13)}) == 3  # seeds differ


@pytest.fixture(scope="module")
def branch(mu001, ens, work):
    """Series mu0.1-from-mu0.01 (start_from = "mu0.01"): refused for seed 12 in WORK/two-ranks (no
    mu0.01 run of that seed there), then seeds 11-12 in WORK; the refusal's result."""
    _, two = mu001
    refused = ens("run", "--series", "mu0.1-from-mu0.01", "--seeds", "12", "--nice", "0", wdir=two, check=False)
    ens("run", "--series", "mu0.1-from-mu0.01", "--seeds", "11-12", "--nice", "0")
    return refused


def test_branch_series_starts_from_its_source(branch, work):
    # it needs its source's run of the same seed, says so, and then starts from exactly that packing
    # (volume fraction and contacts bitwise; the pressure to 1e-6: friction 0.1 instead of 0.01
    # changes the forces of the contacts at the Coulomb limit)
    r = branch
    assert r.returncode != 0 and "run tools/pardem-ensemble run --series mu0.01 --seeds 12 first" in r.stderr, r.stderr
    for seed in (11, 12):
        b, src = rec(work, "mu0.1-from-mu0.01", seed), rec(work, "mu0.01", seed)
        assert b["mu"] == 0.1 and b["seed"] == seed and b["scalars"]["relax_end_t"] is None
        assert b["scalars"]["v0"] == src["scalars"]["v0"] and b["scalars"]["C0"] == src["scalars"]["C0"]
        assert abs(b["scalars"]["p0"] / src["scalars"]["p0"] - 1) < 1e-6, (b["scalars"]["p0"], src["scalars"]["p0"])
        assert b["scalars"]["s_dev_peak"] != rec(work, "mu0.1", seed)["scalars"]["s_dev_peak"]   # another packing than mu0.1's


def test_report(branch, ens, work):
    # claim table between markers, figures
    repro = os.path.join(work, "reproduction.md")
    with open(repro, "w") as f:
        f.write("# head\n\n<!-- ensemble-claims:begin (tools/pardem-ensemble report) -->\nold\n<!-- ensemble-claims:end -->\n\ntail\n")
    ens("report", "--figures", os.path.join(work, "figures"), "--reproduction", repro)
    text = open(repro).read()
    assert text.startswith("# head") and text.rstrip().endswith("tail") and "\nold\n" not in text, text
    assert "| claim | the paper |" in text and "undecided (n < 5)" in text and "reproduced |" not in text
    assert "mu0.1: 3, mu0.01: 3, mu0.1-from-mu0.01: 2" in text
    ctl = [ln for ln in text.splitlines() if ln.startswith("| mu0.1-from-mu0.01 |")]
    assert len(ctl) >= 10 and any("| v0 |" in ln for ln in ctl), ctl   # paired against mu0.1 on seeds 11, 12
    assert all("(n = 2)" in ln and ln.endswith("| undecided (n < 5) |") for ln in ctl), ctl
    row = [ln for ln in text.splitlines() if ln.startswith("| S_dev maximum grows with mu")][0]
    assert "(n = 3)" in row and "no realization" in row, row   # 0.1 - 0.01 paired on 3 seeds; no mu = 0 series
    # the claim set: the claim table again with the branch series standing for mu = 0.1, paired with
    # mu0.01 on the branch's two seeds; its figures carry the set's name
    head = "The claim table again, mu = 0.1 from the mu = 0.01 preparation (series: mu 0 = mu0, mu 0.01 = mu0.01, mu 0.1 = mu0.1-from-mu0.01):"
    assert text.count(head) == 1, text
    rows = [ln for ln in text[text.index(head):].splitlines() if ln.startswith("| S_dev maximum grows with mu")]
    assert len(rows) == 1 and "(n = 2)" in rows[0] and "undecided (n < 5)" in rows[0], rows
    for n in ("ens_fig1_stress.png", "ens_fig2_fabric.png", "ens_fig3_fractions.png", "ens_fig4_polar.png",
              "ens_fig1_stress-branch.png", "ens_fig2_fabric-branch.png", "ens_fig4_polar-branch.png"):
        assert os.path.getsize(os.path.join(work, "figures", n)) > 20000, n
    summary = json.load(open(os.path.join(work, "summary.json")))
    assert sorted(summary["mu0.1"]) == ["11", "12", "13"]
