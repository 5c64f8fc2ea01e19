"""The verdict rules of the claim table (report.py, claims.py), stated once.

A verdict needs at least MIN_N realizations in every series it uses; otherwise it is "undecided".
- sign claims ("grows", "> 0"): reproduced if the 95 % interval excludes 0 on the claimed side,
  not reproduced if it excludes 0 on the other side, undecided if it contains 0;
- value claims ("about 54 %", "near 5 %"): reproduced if the interval lies inside the paper's value
  +- its tolerance, not reproduced if it lies outside, undecided if it straddles an edge.
"""
import math

MIN_N = 5


def scalar(recs, key):
    return {s: r["scalars"].get(key) for s, r in recs.items()}


def fmt(x, pct=False):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return ("%.1f %%" % (100 * x)) if pct else ("%.3g" % x)


def interval_text(d, pct=False):
    if d["n"] == 0:
        return "no realization"
    if d["n"] < 2:
        return "%s (n = 1)" % fmt(d["mean"], pct)
    return "%s [%s, %s] (n = %d)" % (fmt(d["mean"], pct), fmt(d["ci"][0], pct), fmt(d["ci"][1], pct), d["n"])


def sign_verdict(ds, side=+1):
    """ds: list of describe() dicts that must all have the claimed sign."""
    if any(d["n"] < MIN_N for d in ds):
        return "undecided (n < %d)" % MIN_N
    if all(side * d["ci"][0] > 0 if side > 0 else d["ci"][1] < 0 for d in ds):
        return "reproduced"
    if any((d["ci"][1] < 0) if side > 0 else (d["ci"][0] > 0) for d in ds):
        return "not reproduced"
    return "undecided (interval contains 0)"


def band_verdict(ds, lo, hi):
    if any(d["n"] < MIN_N for d in ds):
        return "undecided (n < %d)" % MIN_N
    if all(lo <= d["ci"][0] and d["ci"][1] <= hi for d in ds):
        return "reproduced"
    if any(d["ci"][1] < lo or d["ci"][0] > hi for d in ds):
        return "not reproduced"
    return "undecided (interval straddles the tolerance)"
