#!/usr/bin/python3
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
usage: test_ensemble.py SOURCE_DIR SCRATCH_DIR BINARY"""
import json
import os
import shutil
import signal
import subprocess
import sys
import time

src, work, binary = sys.argv[1:4]
work = os.path.join(work, "ensemble")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
tool = os.path.join(src, "tools", "pardem-ensemble")
cfg = os.path.join(src, "tests", "tools", "ensemble-campaign.toml")
env = dict(os.environ, PARDEM_BIN=binary)


def ens(*args, wdir=work, check=True):
    cmd = ["/usr/bin/python3", tool, "--config", cfg, "--work", wdir] + list(args)
    r = subprocess.run(cmd, capture_output=True, text=True, env=env)
    print(" ".join(cmd[2:]), "->", r.returncode)
    print(r.stdout[-2500:], r.stderr[-2500:])
    if check:
        assert r.returncode == 0, r.stderr
    return r


def rec(series, seed, wdir=work):
    with open(os.path.join(wdir, "records", series, "seed%d.json" % seed)) as f:
        return json.load(f)


ens("run", "--series", "mu0.1", "--seeds", "11-12", "--nice", "0")
assert os.path.isdir(os.path.join(work, "run", "mu0.1", "particles.seed=11"))
first = open(os.path.join(work, "records", "mu0.1", "seed11.json")).read()
r = ens("run", "--series", "mu0.1", "--nice", "0")
assert "[mu0.1 seed 13] starting" in r.stdout and "seed 11] starting" not in r.stdout, r.stdout
assert open(os.path.join(work, "records", "mu0.1", "seed11.json")).read() == first
assert os.path.exists(os.path.join(work, "mu0.1.md"))
# status counts the records and estimates the rest from their median wall time
walls = sorted(rec("mu0.1", sd)["wall_minutes"] for sd in (11, 12, 13))
r = ens("status")
assert "mu0.1           3 of 3 records [11, 12, 13]" in r.stdout, r.stdout
left = 3 * 3 - 3   # three series of three seeds, three records so far
assert "%d realizations remain: about %.0f min of one core at the records' median %.1f min each" % (
    left, walls[1] * left, walls[1]) in r.stdout, r.stdout

# Interrupt mu0.01 seed 11 (SIGUSR1 through mpirun: checkpoint, exit 75), then resume.
cmd = ["/usr/bin/python3", tool, "--config", cfg, "--work", work, "run", "--series", "mu0.01", "--seeds", "11",
       "--nice", "0"]
p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
ts = os.path.join(work, "run", "mu0.01", "particles.seed=11", "timeseries.h5")
while not os.path.exists(ts) and p.poll() is None:
    time.sleep(0.2)
time.sleep(1.0)
children = open("/proc/%d/task/%d/children" % (p.pid, p.pid)).read().split()
assert children, "no mpirun below the driver"
os.kill(int(children[0]), signal.SIGUSR1)
out, err = p.communicate()
print(out, err)
assert p.returncode != 0 and "status 75" in err, (p.returncode, err)
r = ens("run", "--series", "mu0.01", "--nice", "0")
assert "[mu0.01 seed 11] resuming from checkpoint-" in r.stdout, r.stdout
two = os.path.join(work, "two-ranks")
ens("run", "--series", "mu0.01", "--seeds", "11", "--ranks", "2", "--nice", "0", wdir=two)
a, b = rec("mu0.01", 11), rec("mu0.01", 11, two)
assert a["curves"] == b["curves"] and a["scalars"] == b["scalars"], "resumed 1-rank run differs from the 2-rank run"
print("interrupted + resumed (1 rank) == one piece (2 ranks): curves and scalars identical")

# Physics of the records.
for series in ("mu0.1", "mu0.01"):
    for seed in (11, 12, 13):
        x = rec(series, seed)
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
    assert len({json.dumps(rec(series, sd)["scalars"]["s_dev_peak"]) for sd in (11, 12, 13)}) == 3  # seeds differ

# A branch series (start_from = "mu0.01"): it needs its source's run of the same seed, says so,
# and then starts from exactly that packing (volume fraction and contacts bitwise; the pressure to
# 1e-6: friction 0.1 instead of 0.01 changes the forces of the contacts at the Coulomb limit).
r = ens("run", "--series", "mu0.1-from-mu0.01", "--seeds", "12", "--nice", "0", wdir=two, check=False)
assert r.returncode != 0 and "run tools/pardem-ensemble run --series mu0.01 --seeds 12 first" in r.stderr, r.stderr
ens("run", "--series", "mu0.1-from-mu0.01", "--seeds", "11-12", "--nice", "0")
for seed in (11, 12):
    b, src = rec("mu0.1-from-mu0.01", seed), rec("mu0.01", seed)
    assert b["mu"] == 0.1 and b["seed"] == seed and b["scalars"]["relax_end_t"] is None
    assert b["scalars"]["v0"] == src["scalars"]["v0"] and b["scalars"]["C0"] == src["scalars"]["C0"]
    assert abs(b["scalars"]["p0"] / src["scalars"]["p0"] - 1) < 1e-6, (b["scalars"]["p0"], src["scalars"]["p0"])
    assert b["scalars"]["s_dev_peak"] != rec("mu0.1", seed)["scalars"]["s_dev_peak"]   # another packing than mu0.1's

# Report: claim table between markers, figures.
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
print("ensemble campaign: ok")
