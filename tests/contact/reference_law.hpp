#pragma once
// An independent oracle for the contact law, used only by tests: the law of
// contact/linear_spring_dashpot.hpp as a textbook would write it, with Eigen vectors and
// branches (the form an earlier version of the code ran). tests/contact/test_batch.cpp compares
// the production law against it to 1e-12; the production law itself exists once.
#include <algorithm>
#include <cmath>

#include "pardem/contact/linear_spring_dashpot.hpp"
#include "pardem/core/types.hpp"

namespace pardem::contact::reference {

struct PairVelocities {
  const Vec3& vp_i;
  const Vec3& vp_j;  // predicted full-step translational velocities
  const Vec3& wp_i;
  const Vec3& wp_j;  // predicted full-step angular velocities
  const Vec3& vh_i;
  const Vec3& vh_j;  // half-step translational velocities
  const Vec3& wh_i;
  const Vec3& wh_j;  // half-step angular velocities
};

struct ContactForce {
  Vec3 force;  // on i; j receives -force
  Vec3 torque_i, torque_j;
  Vec3 n;                // unit normal from j to i
  Vec3 ft;               // tangential force on i
  double fn = 0;         // normal force (positive repulsive)
  double delta = 0;      // overlap
  bool sliding = false;  // Coulomb limit reached this step
};

// The time over which the spring grows this step: dt, but for a contact that began inside the
// step only the part spent touching (delta / approach speed). Without it the spring starts with an error of O(v_t dt)
// that a sticking contact keeps to its end, and the tangential restitution converges only to first order in dt
// (tools/bench/particle_accuracy.cpp). A spring that is exactly zero is new (or has never been
// displaced, when v_t = 0 and the fraction changes nothing); a sliding spring is never reset to
// exactly zero while kt > 0 (see contact_force).
inline double spring_step(double delta, double approach_h, double dt, double xi2) {
  const double approach_dt = approach_h * dt;
  const bool fresh = (xi2 == 0.0) & (approach_dt > delta);  // (& not &&: no branch)
  return fresh ? delta / (fresh ? approach_dt : 1.0) * dt : dt;
}

// Force of one touching pair (r = |d| < a_i + a_j, d = x_i - x_j through the periodic image).
// xi is the pair's tangential spring (oriented i -> j), updated in place.
// Friction = false: no tangential force, torque or history (mu = 0); every contact counts as
// sliding. Damping = false: gamma_n = gamma_t = 0 terms dropped.
template <bool Friction, bool Damping>
inline void reference_force(const LawParams& p, double dt, const Vec3& d, double r, double a_i, double a_j,
                            const PairVelocities& u, Vec3& xi, ContactForce& out) {
  const double inv_r = 1.0 / r;
  const Vec3 n = d * inv_r;
  const double delta = (a_i + a_j) - r;
  const Vec3 dv = u.vp_i - u.vp_j;
  double fn = p.kn * delta;
  if constexpr (Damping) fn = fn - p.gamma_n * dv.dot(n);
  out.n = n;
  out.delta = delta;
  out.fn = fn;
  out.force = fn * n;
  if constexpr (Friction) {
    const double li = a_i - 0.5 * delta, lj = a_j - 0.5 * delta;  // shortened lever arms
    const Vec3 vc_h = (u.vh_i - u.vh_j) + n.cross(li * u.wh_i + lj * u.wh_j);
    const Vec3 vt_h = vc_h - n * n.dot(vc_h);
    // Keep the spring in the current tangent plane, with its length. When the normal has turned
    // so little that projecting shortens the spring by less than 5e-13 (relative), the rescale
    // (a division and a square root) would change nothing that matters and is skipped.
    const double step = spring_step(delta, -n.dot(u.vh_i - u.vh_j), dt, xi.squaredNorm());
    const double ndx = n.dot(xi);
    if (ndx != 0.0) {
      const double xi2 = xi.squaredNorm();
      const Vec3 xp = xi - n * ndx;
      if (ndx * ndx > 1e-12 * xi2) {
        const double xp2 = xp.squaredNorm();
        xi = xp2 > 0.0 ? Vec3(xp * std::sqrt(xi2 / xp2)) : Vec3::Zero();
      } else {
        xi = xp;
      }
    }
    xi = xi + vt_h * step;
    Vec3 ft = -p.kt * xi;
    Vec3 vt_p = Vec3::Zero();
    if constexpr (Damping) {
      const Vec3 vc_p = dv + n.cross(li * u.wp_i + lj * u.wp_j);
      vt_p = vc_p - n * n.dot(vc_p);
      ft = ft - p.gamma_t * vt_p;
    }
    const double limit = p.mu * std::max(fn, 0.0);
    const double ft2 = ft.squaredNorm();
    out.sliding = ft2 > limit * limit;
    if (out.sliding) {
      ft = ft * (limit / std::sqrt(ft2));
      // The spring that would give exactly the limited force: -kt xi - gamma_t v_t = f_t.
      if (!(p.kt > 0.0)) xi = Vec3::Zero();
      // (times 1/kt, not divided: the SIMD batch does the same and saves three divisions)
      else if constexpr (Damping)
        xi = -(ft + p.gamma_t * vt_p) * (1.0 / p.kt);
      else
        xi = -ft * (1.0 / p.kt);
    }
    out.ft = ft;
    out.force = out.force + ft;
    const Vec3 nxft = n.cross(ft);
    out.torque_i = -li * nxft;
    out.torque_j = -lj * nxft;
  } else {
    out.ft = Vec3::Zero();
    out.sliding = true;
  }
}

}  // namespace pardem::contact::reference
