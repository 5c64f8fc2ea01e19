#pragma once
// Rolling and torsion resistance after Luding (Granular Matter 10 (2008) 235), added to a law with
// friction as a sixth stage (contact/batch.hpp run_batch; docs/physics.md "Rolling and torsion").
// With R* = a_i a_j / (a_i + a_j) and n from j to i:
//   rolling velocity  v_r = -R* n x (w_i - w_j)      (in the tangent plane)
//   torsion velocity  v_o =  R* n . (w_i - w_j)      (along n; a scalar here)
// Each has a spring grown by its half-step velocity times dt (xi_r turned into the tangent plane as
// the tangential spring is, spring_step at first touch), a dashpot on the predicted velocity, and a
// Coulomb-like limit: f_r = -k_r xi_r - gamma_r v_r with |f_r| <= mu_r max(f_n, 0), f_o likewise
// with mu_o; at the limit the spring becomes the one that gives the limited value. They act as
// couples: torques R* n x f_r and R* f_o n on i, the opposite on j, no force, so no contact stress
// (the analysis's stress tensor is the forces' alone). Luding's sign conventions; the torques
// oppose the relative rolling and twisting (tests/contact/test_rolling.cpp).
#include <cmath>

#include "pardem/contact/lane.hpp"
#include "pardem/contact/law_params.hpp"
#include "pardem/contact/linear_spring_dashpot.hpp"

namespace pardem::contact {

template <class Base>
struct WithRollingTorsion : Base {
  static_assert(Base::kTangential, "rolling and torsion resistance need the friction stages");
  static constexpr bool kRolling = true;

  RollingParams r;
  double inv_kr, inv_ko;

  WithRollingTorsion(const LawParams& params, double step)
      : Base(params, step),
        r(params.rolling),
        inv_kr(params.rolling.kr > 0.0 ? 1.0 / params.rolling.kr : 0.0),
        inv_ko(params.rolling.ko > 0.0 ? 1.0 / params.rolling.ko : 0.0) {}

  __attribute__((always_inline)) inline RollPart roll(const ContactIn& c, const NormalPart& q,
                                                      const RollSprings& old) const {
    const L3 n = q.n;
    const double R = c.ai * c.aj / (c.ai + c.aj);
    const double limit_n = q.fn > 0.0 ? q.fn : 0.0;
    const L3 dwh = c.whi - c.whj, dwp = c.wpi - c.wpj;
    // Rolling: the old spring into the tangent plane, its length kept (as the tangential spring).
    const double ndx = dot(n, old.xr);
    const double xr2 = dot(old.xr, old.xr);
    const L3 proj = old.xr - n * ndx;
    const double pp = dot(proj, proj);
    const double keep = std::sqrt(xr2 / (pp > 0.0 ? pp : 1.0));
    const bool rescale = (ndx != 0.0) & (ndx * ndx > 1e-12 * xr2);
    const double scale = rescale ? (pp > 0.0 ? keep : 0.0) : 1.0;
    const double step = spring_step(q.delta, -dot(c.dvh, n), this->dt, xr2 + old.xo * old.xo);
    const L3 vr_h = -R * cross(n, dwh), vr_p = -R * cross(n, dwp);
    const L3 xr = proj * scale + vr_h * step;
    const L3 fr = -r.kr * xr - r.gamma_r * vr_p;
    const double fr2 = dot(fr, fr), lim_r = r.mu_r * limit_n;
    const bool slide_r = fr2 > lim_r * lim_r;
    const double shrink_r = lim_r / std::sqrt(slide_r ? fr2 : 1.0);
    const L3 fr_lim = fr * (slide_r ? shrink_r : 1.0);
    RollPart out;
    const L3 zero{0.0, 0.0, 0.0};  // (no spring without its stiffness: it would grow unbounded)
    out.springs.xr = select(r.kr > 0.0, select(slide_r, -(fr_lim + r.gamma_r * vr_p) * inv_kr, xr), zero);
    // Torsion: a spring along n, no turning needed.
    const double vo_h = R * dot(n, dwh), vo_p = R * dot(n, dwp);
    const double xo = old.xo + vo_h * step;
    const double fo = -r.ko * xo - r.gamma_o * vo_p;
    const double lim_o = r.mu_o * limit_n;
    const bool slide_o = fo * fo > lim_o * lim_o;
    const double fo_lim = slide_o ? (fo > 0.0 ? lim_o : -lim_o) : fo;
    out.springs.xo = r.ko > 0.0 ? (slide_o ? -(fo_lim + r.gamma_o * vo_p) * inv_ko : xo) : 0.0;
    out.t = R * cross(n, fr_lim) + (R * fo_lim) * n;
    return out;
  }
};

}  // namespace pardem::contact
