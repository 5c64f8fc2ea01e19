"""The claim table's rows: the seed paper's statements (and its group's later paper's), each with
the ensemble's value and a verdict by a rule that can fail (verdicts.py; the per-realization
measures of claim_rules.py). ``compare_sets`` writes the sentences that say what a second claim
set (e.g. every mu from the common preparation) changes, so that no summary says more than the
tables."""
from collections import namedtuple

from . import claim_rules as cr
from . import stats
from .verdicts import band_verdict, interval_text, scalar, sign_verdict

MAIN = {"0.1": "mu0.1", "0.01": "mu0.01", "0": "mu0"}

# parts: [(label, describe() dict)], the intervals the verdict used, for compare_sets
Row = namedtuple("Row", "claim paper value verdict parts")


def claim_sets(cfg):
    """[(file-name suffix, {mu: series})]: the main series (the campaign's `main` table, else
    MAIN), then each [[claim_set]] of the campaign (its series standing for those mu, the main
    series for the others)."""
    main = dict(cfg.get("main", MAIN))
    return [("", main)] + [("-" + cs["name"], dict(main, **cs["series"])) for cs in cfg.get("claim_set", [])]


class _Table:
    """The records of one claim set and the helpers the rows share."""

    def __init__(self, recs, names):
        self.m1, self.m01, self.m0 = (recs.get(names.get(mu, ""), {}) for mu in ("0.1", "0.01", "0"))
        self.all = (("0", self.m0), ("0.01", self.m01), ("0.1", self.m1))
        self.rows = []

    def each(self, values, series=None, pct=False):
        """values(records) -> {seed: value}; one interval per mu of `series` (default: all)."""
        series = series or self.all
        ds = [stats.describe(values(r).values()) for _, r in series]
        txt = "; ".join("mu %s: %s" % (mu, interval_text(d, pct)) for (mu, _), d in zip(series, ds))
        return [("mu " + mu, d) for (mu, _), d in zip(series, ds)], txt

    def key(self, k):
        return lambda r: scalar(r, k)

    def curve(self, fn, name):
        return lambda r: cr.per_record(r, fn, name)

    def pairs(self, values, *pairs):
        parts = [("mu %s - %s" % (a, b), stats.paired(values(ra), values(rb))) for (a, ra), (b, rb) in pairs]
        return parts, "; ".join(interval_text(d) for _, d in parts)

    def add(self, claim, paper, parts_txt, verdict_of):
        parts, txt = parts_txt
        self.rows.append(Row(claim, paper, txt, verdict_of([d for _, d in parts]), parts))


def _stress_fabric_rows(t):
    m0, m01, m1 = ("0", t.m0), ("0.01", t.m01), ("0.1", t.m1)
    t.add("S_dev rises to a maximum, then decreases (smoothed drop from the maximum to tau 0.5 minus 3 noise sigma > 0)",
          "decreases slightly", t.each(t.curve(cr.drop_beyond_noise, "s_dev")), sign_verdict)
    t.add("S_dev maximum grows with mu (paired: mu 0.1 - 0.01, mu 0.01 - 0)", "grows",
          t.pairs(t.key("s_dev_peak"), (m1, m01), (m01, m0)), sign_verdict)
    t.add("strain of the S_dev maximum grows with mu (90 %-of-max strain, %, paired)", "grows",
          t.pairs(t.key("s_dev_peak90_strain"), (m1, m01), (m01, m0)), sign_verdict)
    t.add("F_dev peaks near 5 % deviatoric strain for all mu (smoothed maximum, %; tolerance 4-6 %)",
          "5 % (tau_m = 0.17)", t.each(t.key("f_dev_peak_strain")), lambda ds: band_verdict(ds, 4.0, 6.0))
    p1, t1 = t.each(t.curve(cr.peak_strain_over_trace, "*"))
    p2, t2 = t.each(t.curve(cr.peak_strain, "*"))
    t.add("variant: F_dev / tr F peaks near 5 % deviatoric strain for all mu (smoothed maximum on the record's grid, %; "
          "tolerance 4-6 %)", "5 % (tau_m = 0.17)", (p1, "F_dev / tr F: %s. F_dev on the same grid: %s" % (t1, t2)),
          lambda ds: band_verdict(ds, 4.0, 6.0))
    t.add("F_dev falls towards zero after its peak (1 - F(0.5)/F_max > 50 %)", "falls towards zero",
          t.each(t.key("f_dev_fall_fraction"), pct=True), lambda ds: band_verdict(ds, 0.5, 1.0))
    t.add("peak F_dev decreases with mu (paired: mu 0 - 0.01, mu 0.01 - 0.1)", "decreases (group's papers)",
          t.pairs(t.key("f_dev_peak"), (m0, m01), (m01, m1)), sign_verdict)
    t.add("mu = 0.1: F_dev rises again towards tau = 0.5 (smoothed F(0.5) - F(0.35), the paper's tau_r)",
          "from tau_r = 0.35 to a local maximum at 0.5", t.each(t.curve(cr.rise_towards, "f_dev"), (m1,)),
          sign_verdict)
    p1, t1 = t.each(t.key("stress_axial_tau1"))
    p2, t2 = t.each(t.key("fabric_axial_norm_tau1"))
    t.add("after unloading (tau = 1) stress and fabric are not isotropic (signed axial measures, < 0 lateral)",
          "not isotropic", (p1 + p2, "stress: %s. fabric/tr F: %s" % (t1, t2)), lambda ds: sign_verdict(ds, -1))
    p1, t1 = t.each(t.key("stress_axial_cross_after_reversal"))
    p2, t2 = t.each(t.key("fabric_axial_norm_cross_after_reversal"))
    t.add("unloading: the stress and the fabric turn lateral (zero crossing of the signed measures, strain unloaded "
          "since tau = 0.5, %)", "delayed reversal (Fig. 1 plots abs(S_dev))",
          (p1 + p2, "stress: %s. fabric: %s" % (t1, t2)), lambda ds: "measured (no paper value)")
    for mu, r in t.all:
        t.add("mu = %s: on unloading the fabric reverses before the stress (strain at the stress's zero crossing "
              "minus the fabric's, %%)" % mu, "fabric slightly earlier (group's later paper)",
              t.each(t.curve(cr.reversal_lead, None), ((mu, r),)), sign_verdict)


def _contact_rows(t):
    m1 = (("0.1", t.m1),)
    t.add("mu = 0.1: most contacts stick (sliding fraction, mean over the cycle < 50 %)", "most stick",
          t.each(t.key("sliding_mean_cycle"), m1, pct=True), lambda ds: band_verdict(ds, 0.0, 0.5))
    t.add("mu = 0.1: very few contacts slide (sliding fraction, mean over the cycle < %d %%, stated before looking)"
          % round(100 * cr.FEW), "very few slide", t.each(t.key("sliding_mean_cycle"), m1, pct=True),
          lambda ds: band_verdict(ds, 0.0, cr.FEW))
    for key, paper in (("phi_wst_window_tau0.5", 0.54), ("phi_sst_window_tau0.5", 0.46)):
        t.add("mu = 0.1, tau = 0.5: %s (window-averaged, tolerance +- 3 points)" %
              ("weak sticking" if "wst" in key else "strong sticking"), "%d %%" % round(100 * paper),
              t.each(t.key(key), m1, pct=True), lambda ds, p=paper: band_verdict(ds, p - 0.03, p + 0.03))
    t.add("mu = 0.1: weak sliding rises more strongly after reversal (window mean at tau 0.55 - at tau 0.05)",
          "stronger on unloading", t.each(t.key("early_weak_sliding_unload_minus_load"), m1, pct=True), sign_verdict)
    p1, t1 = t.each(t.key("sliding_window_decay_loading"), m1, pct=True)
    p2, t2 = t.each(t.key("sliding_window_decay_unloading"), m1, pct=True)
    t.add("mu = 0.1: sliding decays at tau = 0.5 and 1 (window value / branch maximum < 50 %)", "decays",
          (p1 + p2, "tau 0.5: %s. tau 1: %s" % (t1, t2)), lambda ds: band_verdict(ds, 0.0, 0.5))
    t.add("lower mu: larger fluctuations of the contact fractions (noise of the weak-sliding fraction on each "
          "branch, paired mu 0.01 - 0.1; mu 0 left out: there every contact slides)", "larger (Fig. 3 paragraph)",
          t.pairs(t.curve(cr.branch_noise, "phi_wsl"), (("0.01", t.m01), ("0.1", t.m1))), sign_verdict)
    t.add("S_dev roughness by mu (rms 2nd difference on the tau grid, paired: 0.01 - 0.1, 0 - 0.01)",
          "no claim (the paper's fluctuation sentence is on the fractions)",
          t.pairs(t.key("s_dev_roughness"), (("0.01", t.m01), ("0.1", t.m1)), (("0", t.m0), ("0.01", t.m01))), lambda ds: "measured (no paper claim)")


def _polar_rows(t):
    m1 = (("0.1", t.m1),)
    t.add("mu = 0.1, tau = 0.5: strong forces vertical (a2 of mean f_n > 0)", "vertical",
          t.each(t.key("a2_mean_fn_tau0.5"), m1), sign_verdict)
    t.add("mu = 0.1: many more contacts appear in the horizontal plane by tau = 0.5 (change of a2 of P(theta) from "
          "tau 0.2 to 0.5, from the fabric: a2 = 5 (F_zz - (F_xx + F_yy)/2) / tr F; < 0)", "many more horizontal",
          t.each(t.curve(cr.a2_change, "fabric_axial_norm"), m1), lambda ds: sign_verdict(ds, -1))
    t.add("mu = 0.1, tau = 0.5: friction mobilized perpendicular to the axis (a2 of mobilization < 0)",
          "mostly perpendicular", t.each(t.key("a2_mean_mobilization_tau0.5"), m1), lambda ds: sign_verdict(ds, -1))

    def abs_a4(r):
        return {s: abs(v) if v is not None else None for s, v in scalar(r, "a4_density_tau0.5").items()}
    t.add("order-four contact anisotropy with friction (abs(a4) of P(theta) at tau 0.5, paired mu 0.1 - 0)",
          "with friction", t.pairs(abs_a4, (("0.1", t.m1), ("0", t.m0))), sign_verdict)


def claims(recs, names=MAIN):
    """Rows (claim, paper, ensemble value, verdict, parts) from the records of the series that
    `names` gives for each mu (the main series by default; a claim set of the campaign substitutes
    others, e.g. every mu from the common frictionless preparation)."""
    t = _Table(recs, names)
    _stress_fabric_rows(t)
    _contact_rows(t)
    _polar_rows(t)
    return t.rows


def compare_sets(rows_a, rows_b, title_b):
    """Sentences on what claim set B changes against A, claim by claim: verdicts that differ, and
    parts (a mu, or a paired difference) whose mean changes sign; the rest is said to agree."""
    changed, flips, same = [], [], 0
    for a, b in zip(rows_a, rows_b):
        assert a.claim == b.claim, (a.claim, b.claim)
        if a.verdict != b.verdict:
            changed.append("%s: %s -> %s" % (a.claim, a.verdict, b.verdict))
        else:
            same += 1
        for (la, da), (_, db) in zip(a.parts, b.parts):
            if da["n"] and db["n"] and da["mean"] * db["mean"] < 0:
                flips.append("%s (%s): %s -> %s" % (a.claim, la, interval_text(da), interval_text(db)))
    out = ["%s, against the main claim set (generated from the two tables): %d of %d verdicts are the same."
           % (title_b[0].upper() + title_b[1:], same, len(rows_a))]
    out += ["- verdict changed: " + c for c in changed] or ["- no verdict changed"]
    out += ["- sign changed: " + f for f in flips] or ["- no mean changed sign"]
    return out
