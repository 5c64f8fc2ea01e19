"""accuracy.py's plan: the scenes and the runs of each (dt, integrator, skin, output cadence,
perturbed starts), and the small helpers every part uses."""
from __future__ import annotations

import datetime as _dt
import hashlib
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
RESULTS = REPO / "tools" / "bench" / "results"

# Scenes: base job, the window of the error metric, the derived phases, output rows per tc_min.
SCENES = {
    "quick": {
        "job": "jobs/quick.toml", "window": (0.0, 0.5), "window_full": (0.0, 1.0),
        "window_early": (0.0, 0.03),   # before the first contact events decorrelate the runs
        "tau_end": None,           # the job's full cycle (load + unload)
        "every_per_N": 4,          # output.every = 4 N steps: every 4 tc_min (= 200 steps at tc/50)
    },
    "uniaxial": {
        "job": "jobs/uniaxial.toml", "window": (0.0, 0.25), "window_full": None,
        "window_early": (0.0, 0.03),
        "tau_end": 0.25,           # loading to tau = 0.25 only, the unload phase dropped
        "every_per_N": 10,         # = 500 steps at tc/50, the job's output.every
    },
}


def log(msg: str) -> None:
    print(f"[{_dt.datetime.now().strftime('%H:%M:%S')}] {msg}", flush=True)


def sha(data: bytes | str, n: int = 12) -> str:
    if isinstance(data, str):
        data = data.encode()
    return hashlib.sha256(data).hexdigest()[:n]


# ---------------------------------------------------------------------------------------------
# The plan: which runs

def plan_runs(scene: str, ref_N: int, quick_repeats: int) -> list[dict]:
    """One dict per run: label, N (dt = tc_min / N), integrator, skin, start ('base' or the index
    of the perturbed particle, with amp = the perturbation), role (ref, sweep, skin, cadence,
    floor), compare_to (the run it is measured against; default the reference), every_scale
    (output cadence relative to the default) and timing repeats."""
    R = []
    ref = f"ref-N{ref_N}"

    def add(label, N, integ="predictor", skin=0.1, start="base", role="sweep", every_scale=1.0,
            repeats=1, amp=None, compare_to=None):
        R.append(dict(label=label, N=N, integrator=integ, skin=skin, start=start, role=role,
                      every_scale=every_scale, repeats=repeats, compare_to=compare_to or ref,
                      amp=amp if start != "base" else None))

    def floor(label, N, k, amp, integ="predictor"):
        add(label, N, integ=integ, start=k, amp=amp, role="floor",
            compare_to=ref if N == ref_N else f"{integ}-N{N}")

    # timing repeats: only the short runs of the quick scene (the trajectory is the same bits)
    def rep(N):
        return quick_repeats if (scene == "quick" and N <= 50) else 1

    add(ref, ref_N, role="ref")
    for N in (10, 20, 50, 100, 200):
        if N < ref_N:
            add(f"predictor-N{N}", N, repeats=rep(N))
    for N in (10, 20, 50, 100, 200):
        if N < ref_N and (scene == "quick" or N <= 50):
            add(f"half-step-N{N}", N, integ="half-step", repeats=rep(N))
    for sk in (0.05, 0.2, 0.4):
        add(f"skin{sk:g}-N50", 50, skin=sk, role="skin", repeats=rep(50))
    # chaos floors: the same run from a perturbed packing, against the unperturbed one
    floor("predictor-N50-pert1", 50, 1, 1e-12)
    floor("predictor-N50-a1e-06-p1", 50, 1, 1e-6)
    floor("predictor-N50-a1e-06-p2", 50, 2, 1e-6)
    if scene == "quick":
        floor("predictor-N50-pert2", 50, 2, 1e-12)
        floor("predictor-N50-a1e-09-p1", 50, 1, 1e-9)
        floor("predictor-N50-a0.0001-p1", 50, 1, 1e-4)
        floor("half-step-N50-pert1", 50, 1, 1e-12, integ="half-step")
        floor("half-step-N50-a1e-06-p1", 50, 1, 1e-6, integ="half-step")
        add("cadence0.1-N50", 50, every_scale=0.1, role="cadence", repeats=rep(50))
        add("cadence10-N50", 50, every_scale=10.0, role="cadence", repeats=rep(50))
        floor(f"{ref}-pert1", ref_N, 1, 1e-12)
        floor(f"{ref}-pert2", ref_N, 2, 1e-12)
        floor(f"{ref}-pert3", ref_N, 3, 1e-12)
        floor(f"{ref}-a1e-06-p1", ref_N, 1, 1e-6)
        floor("predictor-N50-a1e-06-p3", 50, 3, 1e-6)
    else:  # the long references last: the cheap runs first, so that a stopped sweep has them
        R = R[1:] + R[:1]
        floor(f"{ref}-pert1", ref_N, 1, 1e-12)
    return R
