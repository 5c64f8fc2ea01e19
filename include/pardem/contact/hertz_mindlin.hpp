#pragma once
// The Hertz-Mindlin contact law (docs/physics.md, "Hertz-Mindlin"), a per-contact function with the
// stages of the linear law (contact/batch.hpp runs it on SIMD lanes). One elastic material
// (contact::HertzMaterial): with R* = a_i a_j / (a_i + a_j), m* = m_i m_j / (m_i + m_j) and
// S_n = 2 E* sqrt(R* delta), S_t = 8 G* sqrt(R* delta) the tangent stiffnesses,
//   f_n = (4/3) E* sqrt(R*) delta^(3/2) - gamma_n v_n,   gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*),
//   f_t = -S_t xi - gamma_t v_t,                         gamma_t = -2 sqrt(5/6) beta sqrt(S_t m*),
// |f_t| <= mu max(f_n, 0), beta = ln e / sqrt(ln^2 e + pi^2). The damping is Tsuji et al.'s
// (Powder Technol. 71 (1992) 239): a dashpot growing as delta^(1/4) makes the restitution
// independent of the impact speed; the coefficient is the form of LIGGGHTS and EDEM (and LAMMPS
// `damping tsuji` up to its constant). Mindlin's spring: xi is the tangential displacement since
// the contact began (turned into the tangent plane and grown exactly as in the linear law), and its
// force uses the present stiffness S_t(delta): LAMMPS's `tangential mindlin` (no rescaling of xi
// when delta shrinks). At the Coulomb limit xi becomes the spring that gives the limited force.
// Everything else (the normal without clipping, the rotation of the spring, spring_step, the
// half-step and predicted velocities) is the linear law's, and so are its bits where they share
// operations: the stages that do not involve a stiffness are the linear law's own code.
#include <cmath>

#include "pardem/contact/lane.hpp"
#include "pardem/contact/law_params.hpp"
#include "pardem/contact/linear_spring_dashpot.hpp"

namespace pardem::contact {

template <bool Friction, bool Damping>
struct HertzMindlin {
  static constexpr bool kTangential = Friction;
  static constexpr bool kStiffnessVaries = true;  // the stress probe asks tangent() per lane
  static constexpr bool kRolling = false;  // no rolling or torsion springs (contact/rolling_torsion.hpp)

  LinearSpringDashpot<Friction, Damping> linear;  // the rotation of the spring and the Coulomb test
  double dt;
  double e_star, g_star;
  double damping;     // -2 sqrt(5/6) beta (>= 0)
  double mass_coeff;  // rho 4 pi / 3: m = mass_coeff a^3

  HertzMindlin(const LawParams& params, double step)
      : linear(params, step),
        dt(step),
        e_star(params.hertz.e_star()),
        g_star(params.hertz.g_star()),
        damping(-2.0 * std::sqrt(5.0 / 6.0) * params.hertz.beta()),
        mass_coeff(params.hertz.density * 4.0 / 3.0 * 3.14159265358979323846) {}

  // sqrt(R* delta) of the pair (delta <= 0, which rounding can give at first touch: 0).
  __attribute__((always_inline)) inline double root(double ai, double aj, double delta) const {
    const double d = delta > 0.0 ? delta : 0.0;
    return std::sqrt(ai * aj / (ai + aj) * d);
  }
  __attribute__((always_inline)) inline double reduced_mass(double ai, double aj) const {
    const double mi = mass_coeff * (ai * ai * ai), mj = mass_coeff * (aj * aj * aj);
    return mi * mj / (mi + mj);
  }
  // The tangent stiffnesses S_n and S_t at the overlap (the stress probe's affine stiffness).
  __attribute__((always_inline)) inline Stiffness tangent(double ai, double aj, double delta) const {
    const double q = root(ai, aj, delta);
    return {2.0 * e_star * q, 8.0 * g_star * q};
  }
  // The tangential stiffness and dashpot of a contact with this overlap.
  struct Tangential {
    double kt, gamma_t;
  };
  __attribute__((always_inline)) inline Tangential tangential(double ai, double aj, double delta) const {
    Tangential t;
    t.kt = 8.0 * g_star * root(ai, aj, delta);
    t.gamma_t = 0.0;
    if constexpr (Damping) t.gamma_t = damping * std::sqrt(t.kt * reduced_mass(ai, aj));
    return t;
  }

  __attribute__((always_inline)) inline ContactOut operator()(const ContactIn& c) const {
    const NormalPart q = normal(c);
    if constexpr (Friction) {
      return limit(c, q, spring(c, q));
    } else {
      return frictionless_out(q, c);
    }
  }

  __attribute__((always_inline)) inline NormalPart normal(const ContactIn& c) const {
    NormalPart q;
    const double r = std::sqrt(c.r2);
    q.n = c.d * (1.0 / r);
    q.delta = (c.ai + c.aj) - r;
    const double s = root(c.ai, c.aj, q.delta);  // sqrt(R* delta)
    q.fn = (4.0 / 3.0) * e_star * s * q.delta;
    if constexpr (Damping) {
      const double gamma_n = damping * std::sqrt(2.0 * e_star * s * reduced_mass(c.ai, c.aj));
      q.fn = q.fn - gamma_n * dot(c.dvp, q.n);
    }
    return q;
  }

  __attribute__((always_inline)) inline Rotation rotate(const ContactIn& c, const NormalPart& q) const {
    return linear.rotate(c, q);
  }
  __attribute__((always_inline)) inline SpringPart spring(const ContactIn& c, const NormalPart& q) const {
    return spring(c, q, rotate(c, q));
  }
  __attribute__((always_inline)) inline SpringPart spring(const ContactIn& c, const NormalPart& q,
                                                          const Rotation& rot) const {
    const L3 n = q.n;
    const double delta = q.delta;
    const double li = c.ai - 0.5 * delta, lj = c.aj - 0.5 * delta;
    const L3 vc_h = c.dvh + cross(n, li * c.whi + lj * c.whj);
    const L3 vt_h = vc_h - n * dot(n, vc_h);
    const double step = spring_step(delta, -dot(c.dvh, n), dt, rot.xi2);
    const Tangential t = tangential(c.ai, c.aj, delta);
    SpringPart s;
    s.xi = rot.proj * rot.scale + vt_h * step;
    s.ft = -t.kt * s.xi;
    s.vt_p = L3{0.0, 0.0, 0.0};
    if constexpr (Damping) {
      const L3 vc_p = c.dvp + cross(n, li * c.wpi + lj * c.wpj);
      s.vt_p = vc_p - n * dot(n, vc_p);
      s.ft = s.ft - t.gamma_t * s.vt_p;
    }
    return s;
  }

  __attribute__((always_inline)) inline Coulomb coulomb(double fn, L3 ft) const { return linear.coulomb(fn, ft); }
  __attribute__((always_inline)) inline ContactOut limit(const ContactIn& c, const NormalPart& q,
                                                         const SpringPart& s) const {
    return limit(c, q, s, coulomb(q.fn, s.ft));
  }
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
    // The sliding spring gives exactly the limited force at the present stiffness:
    // -S_t xi - gamma_t v_t = f_t. (S_t > 0 whenever delta > 0; the safe operand only for delta <= 0.)
    const Tangential t = tangential(c.ai, c.aj, q.delta);
    const double inv_kt = 1.0 / (t.kt > 0.0 ? t.kt : 1.0);
    L3 xi_lim;
    if constexpr (Damping)
      xi_lim = -(ft_lim + t.gamma_t * s.vt_p) * inv_kt;
    else
      xi_lim = -ft_lim * inv_kt;
    const L3 zero{0.0, 0.0, 0.0};
    o.xi = select(slide & (t.kt > 0.0), xi_lim, select(slide, zero, s.xi));
    o.ft = ft_lim;
    o.sliding = slide;
    o.f = fn * n + ft_lim;
    const L3 nxft = cross(n, ft_lim);
    o.ti = -li * nxft;
    o.tj = -lj * nxft;
    return o;
  }
};

}  // namespace pardem::contact
