#include "pardem/integrate/verlet.hpp"

#include "pardem/core/components.hpp"

#include <algorithm>
#include <cmath>

namespace pardem {

namespace {

// One pass over the owned particles: the translational kick and drift, and the rotational kick in
// the same pass (one stream of loop control and pointers instead of two; the values and their
// order per particle are those of separate loops). Plain maxima (no index): the fastest particle
// is looked for only when it is reported (fastest_particle, on a blow-up).
template <bool Rotation, bool Predict>
void kick_drift_pass(ParticleStore& s, const Box& box, const Box& box_next, double dt, MotionReport& report) {
  const double h = 0.5 * dt;
  const double sx = box.to_fixed(0), sy = box.to_fixed(1), sz = box.to_fixed(2);
  const double nx = box_next.to_length(0), ny = box_next.to_length(1), nz = box_next.to_length(2);
  const size_t n = static_cast<size_t>(s.n_owned);
  const double* __restrict v = components(s.v);
  double* __restrict vh = components(s.vh);
  double* __restrict vp = components(s.vp);
  const ForceTorque* __restrict ft = s.force_torque.data();
  const double* __restrict m = s.mass.data();
  std::uint64_t* __restrict pos = components(s.pos);
  const std::uint64_t* __restrict ref = components(s.pos_ref);
  const double* __restrict w = components(s.w);
  double* __restrict wh = components(s.wh);
  double* __restrict wp = components(s.wp);
  const double* __restrict in = s.inertia.data();
  const double scale[3] = {sx, sy, sz}, len[3] = {nx, ny, nz};
  double max2 = 0.0, disp2 = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double k = h * (1.0 / m[i]);  // (1 / m, then a product: ParticleKick)
    double d2 = 0.0, e2 = 0.0;
    for (size_t a = 0; a < 3; ++a) {
      const size_t q = 3 * i + a;
      const double dv = ft[i].f[a] * k;
      const double half = v[q] + dv;
      vh[q] = half;
      vp[q] = Predict ? half + dv : half;
      const double dx = dt * half;
      d2 = d2 + dx * dx;
      pos[q] = fixed_advance(pos[q], dx, scale[a]);
      const double e = fixed_separation(pos[q], ref[q], len[a]);
      e2 = e2 + e * e;
    }
    max2 = std::max(max2, d2);
    disp2 = std::max(disp2, e2);
    if constexpr (Rotation) {
      const double kw = h * (1.0 / in[i]);
      const double dw0 = ft[i].t[0] * kw, dw1 = ft[i].t[1] * kw, dw2 = ft[i].t[2] * kw;
      const double h0 = w[3 * i] + dw0, h1 = w[3 * i + 1] + dw1, h2 = w[3 * i + 2] + dw2;
      wh[3 * i] = h0;  // (written out: as a loop, GCC versions it with alias checks per particle)
      wh[3 * i + 1] = h1;
      wh[3 * i + 2] = h2;
      wp[3 * i] = Predict ? h0 + dw0 : h0;
      wp[3 * i + 1] = Predict ? h1 + dw1 : h1;
      wp[3 * i + 2] = Predict ? h2 + dw2 : h2;
    }
  }
  report.max_step = std::sqrt(max2);
  report.max_displacement = std::sqrt(disp2);
}

}  // namespace

void kick_drift(ParticleStore& s, const Box& box, const Box& box_next, double dt, bool rotation, MotionReport& report,
                bool predict) {
  if (rotation && predict)
    kick_drift_pass<true, true>(s, box, box_next, dt, report);
  else if (rotation)
    kick_drift_pass<true, false>(s, box, box_next, dt, report);
  else if (predict)
    kick_drift_pass<false, true>(s, box, box_next, dt, report);
  else
    kick_drift_pass<false, false>(s, box, box_next, dt, report);
}

GlobalId fastest_particle(const ParticleStore& s, double dt) {
  double best = -1.0;
  GlobalId who = 0;
  for (Index i = 0; i < s.n_owned; ++i) {
    const double d2 = (dt * s.vh[i]).squaredNorm();
    if (d2 > best) {
      best = d2;
      who = s.gid[i];
    }
  }
  return who;
}

Index kick(ParticleStore& s, double dt, bool rotation) {
  const size_t n = static_cast<size_t>(s.n_owned);
  const ParticleKick k(s, dt);
  const ForceTorque* ft = s.force_torque.data();
  bool finite = true;
  for (size_t i = 0; i < n; ++i) finite &= k.translation(i, ft[i].f);
  if (rotation)
    for (size_t i = 0; i < n; ++i) finite &= k.rotation(i, ft[i].t);
  return finite ? -1 : first_non_finite(s);
}

double max_displacement(const ParticleStore& s, const Box& box) {
  double max2 = 0.0;
  for (Index i = 0; i < s.n_owned; ++i) {
    const double d2 = box.separation(s.pos[i], s.pos_ref[i]).squaredNorm();
    if (d2 > max2) max2 = d2;
  }
  return std::sqrt(max2);
}

Index first_non_finite(const ParticleStore& s) {
  for (Index i = 0; i < s.n_owned; ++i) {
    const double x = s.v[i].sum() + s.force(i).sum() + s.w[i].sum();
    if (!std::isfinite(x)) return i;
  }
  return -1;
}

}  // namespace pardem
