#pragma once
// The linear spring-dashpot contact law with a tangential spring and a Coulomb limit
// (Luding 2008; ../shared/reference/physics.md section 2), written once as a per-contact
// function. The force loop runs it on SIMD lanes through contact/batch.hpp; a scalar caller
// calls it directly. There is no second copy of it anywhere.
//
// Choices (docs/physics.md): the normal force is not clipped at zero (the analytic tc and e_n hold
// exactly), but the Coulomb limit uses max(f_n, 0); the tangential spring is rotated into the new
// tangent plane with its length kept; the spring grows with the half-step (mid-interval) relative
// velocity, and dissipative forces use the predicted full-step velocity, so that the scheme is
// second order (integrate/verlet.hpp); a new contact's spring grows only over the part of its
// first step spent in contact (spring_step). Normal relative velocity uses translation only: the
// rotational part n . (n x w) is zero in exact arithmetic, and leaving it out keeps the
// frictionless kernel bitwise equal to the general one at mu = 0. The spring's length is restored
// only when projecting shortened it measurably (see below).
//
// Branch-free: sticking and sliding, rescaled or not, are both computed and selected, and
// divisions and roots get a safe operand on the lanes that do not use them. A conditional
// division would keep the batch loop scalar on SIMD sets without masks (AVX2).
#include <cmath>

#include "pardem/contact/lane.hpp"
#include "pardem/contact/law_params.hpp"

namespace pardem::contact {

// The time over which the spring grows this step: dt, but for a contact that began inside the
// step only the part spent touching (delta / approach speed). Without it the spring starts with
// an error of O(v_t dt) that a sticking contact keeps to its end, and the tangential restitution
// converges only to first order in dt (tools/bench/particle_accuracy.cpp). A spring that is
// exactly zero is new (or has never been displaced, when v_t = 0 and the fraction changes
// nothing); a sliding spring is never reset to exactly zero while kt > 0.
inline double spring_step(double delta, double approach_h, double dt, double xi2) {
  const double approach_dt = approach_h * dt;
  const bool fresh = (xi2 == 0.0) & (approach_dt > delta);  // (& not &&: no branch)
  return fresh ? delta / (fresh ? approach_dt : 1.0) * dt : dt;
}

// Friction = false: no tangential force, torque or history (mu = 0); every contact counts as
// sliding. Damping = false: the gamma_n and gamma_t terms are dropped. Both give the bits of the
// general law with those terms zero.
template <bool Friction, bool Damping>
struct LinearSpringDashpot {
  static constexpr bool kTangential = Friction;  // reads and writes the spring and rotations
  static constexpr bool kStiffnessVaries = false;  // kn and kt are constants (the stress probe's)
  static constexpr bool kRolling = false;  // no rolling or torsion springs (contact/rolling_torsion.hpp)

  LawParams p;
  double dt;
  double inv_kt;  // one division per law, not three per contact
  // (No bool member such as have_kt: a bool read inside the batch loop is a bit-precision type
  // that GCC 12 cannot vectorise; the law tests p.kt > 0.0 instead.)

  LinearSpringDashpot(const LawParams& params, double step)
      : p(params), dt(step), inv_kt(params.kt > 0.0 ? 1.0 / params.kt : 0.0) {}

  // The law in stages: normal -> rotate -> spring -> coulomb -> limit. One contact: operator()
  // calls them in turn; run_batch runs each over the whole batch, so that the lanes' dependent
  // roots and divisions overlap (contact/batch.hpp).
  __attribute__((always_inline)) inline ContactOut operator()(const ContactIn& c) const {
    const NormalPart q = normal(c);
    if constexpr (Friction) {
      return limit(c, q, spring(c, q));
    } else {
      return frictionless_out(q, c);
    }
  }

  // The normal, the overlap and the normal force.
  __attribute__((always_inline)) inline NormalPart normal(const ContactIn& c) const {
    NormalPart q;
    const double r = std::sqrt(c.r2);
    q.n = c.d * (1.0 / r);
    q.delta = (c.ai + c.aj) - r;
    q.fn = p.kn * q.delta;
    if constexpr (Damping) q.fn = q.fn - p.gamma_n * dot(c.dvp, q.n);
    return q;
  }

  // The tangential stages (friction only). The spring rotated into the tangent plane and grown,
  // and its force before the Coulomb limit:
  __attribute__((always_inline)) inline SpringPart spring(const ContactIn& c, const NormalPart& q) const {
    return spring(c, q, rotate(c, q));
  }
  // The old spring into the current tangent plane, its length restored when the
  // projection shortened it by more than 5e-13 (relative): below that the rescale would change
  // nothing that matters.
  __attribute__((always_inline)) inline Rotation rotate(const ContactIn& c, const NormalPart& q) const {
    Rotation rot;
    const double ndx = dot(q.n, c.xi);
    rot.xi2 = dot(c.xi, c.xi);
    rot.proj = c.xi - q.n * ndx;
    const double pp = dot(rot.proj, rot.proj);
    const bool rescale = (ndx != 0.0) & (ndx * ndx > 1e-12 * rot.xi2);
    const double root = std::sqrt(rot.xi2 / (pp > 0.0 ? pp : 1.0));
    rot.scale = rescale ? (pp > 0.0 ? root : 0.0) : 1.0;
    return rot;
  }
  // The spring grown by the tangential motion, and its force before the Coulomb limit.
  __attribute__((always_inline)) inline SpringPart spring(const ContactIn& c, const NormalPart& q,
                                                          const Rotation& rot) const {
    const L3 n = q.n;
    const double delta = q.delta;
    const double li = c.ai - 0.5 * delta, lj = c.aj - 0.5 * delta;  // shortened lever arms
    // Half-step tangential velocity of the contact point.
    const L3 vc_h = c.dvh + cross(n, li * c.whi + lj * c.whj);
    const L3 vt_h = vc_h - n * dot(n, vc_h);
    const double step = spring_step(delta, -dot(c.dvh, n), dt, rot.xi2);
    SpringPart s;
    s.xi = rot.proj * rot.scale + vt_h * step;
    s.ft = -p.kt * s.xi;
    s.vt_p = L3{0.0, 0.0, 0.0};
    if constexpr (Damping) {
      const L3 vc_p = c.dvp + cross(n, li * c.wpi + lj * c.wpj);
      s.vt_p = vc_p - n * dot(n, vc_p);
      s.ft = s.ft - p.gamma_t * s.vt_p;
    }
    return s;
  }

  // The Coulomb limit: whether the contact slides, and the factor of its tangential force.
  __attribute__((always_inline)) inline Coulomb coulomb(double fn, L3 ft) const {
    Coulomb k;
    const double limit = p.mu * (fn > 0.0 ? fn : 0.0);
    const double ft2 = dot(ft, ft);
    const bool slide = ft2 > limit * limit;
    const double shrink = limit / std::sqrt(slide ? ft2 : 1.0);  // (ft2 > 0 whenever slide)
    k.factor = slide ? shrink : 1.0;
    k.slide = slide ? 1 : 0;
    return k;
  }
  __attribute__((always_inline)) inline ContactOut limit(const ContactIn& c, const NormalPart& q,
                                                         const SpringPart& s) const {
    return limit(c, q, s, coulomb(q.fn, s.ft));
  }
  // The limited force, the spring and the torques (reads of c only the radii).
  __attribute__((always_inline)) inline ContactOut limit(const ContactIn& c, const NormalPart& q, const SpringPart& s,
                                                         const Coulomb& k) const {
    ContactOut o;
    const L3 n = q.n;
    const double fn = q.fn;
    const double li = c.ai - 0.5 * q.delta, lj = c.aj - 0.5 * q.delta;
    o.n = n;
    o.fn = fn;
    o.delta = q.delta;
    const bool slide = k.slide != 0;
    const L3 ft_lim = s.ft * k.factor;
    // A sliding spring becomes the one that gives exactly the limited force,
    // -kt xi - gamma_t v_t = f_t (times 1/kt, not divided); without a spring (kt = 0) it is zero.
    L3 xi_lim;
    if constexpr (Damping)
      xi_lim = -(ft_lim + p.gamma_t * s.vt_p) * inv_kt;
    else
      xi_lim = -ft_lim * inv_kt;
    const L3 zero{0.0, 0.0, 0.0};
    o.xi = select(slide & (p.kt > 0.0), xi_lim, select(slide, zero, s.xi));  // (& not &&: no branch)
    o.ft = ft_lim;
    o.sliding = slide;
    o.f = fn * n + ft_lim;
    const L3 nxft = cross(n, ft_lim);
    o.ti = -li * nxft;
    o.tj = -lj * nxft;
    return o;
  }
};

// Contact duration and restitution of the normal law for a pair of masses (physics.md 1).
struct PairTiming {
  double m_red = 0, omega0 = 0, eta = 0, tc = 0, e_n = 0;
  bool overdamped = false;
};
PairTiming normal_timing(const LawParams& p, double m_i, double m_j);
// The tangential oscillation of two spheres in sticking contact (with rotation):
// omega_t^2 = kt (1/m_i + 1/m_j + a_i^2/I_i + a_j^2/I_j) = 3.5 kt / m_red for solid spheres.
PairTiming tangential_timing(const LawParams& p, double m_i, double m_j);
// Hertz-Mindlin, for an impact at speed v of spheres a_i, a_j (masses m_i, m_j): tc is the
// undamped Hertz duration 2 (delta_max / v) * sqrt(pi) Gamma(7/5) / Gamma(9/10) = 2.8683
// (m*^2 / (R* E*^2 v))^(1/5); omega0 = sqrt(S_n / m*) with the tangent stiffness S_n at delta_max
// (the stiffest the contact gets), eta = the dashpot's rate at delta_max, e_n the material's.
// Tangential: omega_t^2 = 3.5 S_t / m* with S_t = 8 G* sqrt(R* delta_max).
PairTiming hertz_timing(const LawParams& p, double m_i, double m_j, double a_i, double a_j, double v);
PairTiming hertz_tangential_timing(const LawParams& p, double m_i, double m_j, double a_i, double a_j, double v);
// The largest overlap of that impact: delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5).
double hertz_max_overlap(const LawParams& p, double m_i, double m_j, double a_i, double a_j, double v);

}  // namespace pardem::contact
