#include "pardem/integrate/verlet.hpp"

#include <algorithm>
#include <cmath>

namespace pardem {

void kick_drift(ParticleStore& s, const Box& box, const Box& box_next, double dt, bool rotation,
                MotionReport& report, bool predict) {
  const double h = 0.5 * dt;
  const double sx = box.to_fixed(0), sy = box.to_fixed(1), sz = box.to_fixed(2);
  const double nx = box_next.to_length(0), ny = box_next.to_length(1), nz = box_next.to_length(2);
  double max2 = 0.0, disp2 = 0.0;
  Index fastest = -1;
  for (Index i = 0; i < s.n_owned; ++i) {
    const Vec3 dv = s.f[i] * (h * s.inv_mass[i]);
    const Vec3 vh = s.v[i] + dv;
    s.vh[i] = vh;
    s.vp[i] = predict ? Vec3(vh + dv) : vh;
    const Vec3 dx = dt * vh;
    const double d2 = dx.squaredNorm();
    if (!(d2 <= max2)) { max2 = d2; fastest = i; }
    FixedPos& p = s.pos[i];
    p.c[0] = fixed_advance(p.c[0], dx[0], sx);
    p.c[1] = fixed_advance(p.c[1], dx[1], sy);
    p.c[2] = fixed_advance(p.c[2], dx[2], sz);
    const FixedPos& r = s.pos_ref[i];
    const double ex = static_cast<double>(fixed_delta(p.c[0], r.c[0])) * nx;
    const double ey = static_cast<double>(fixed_delta(p.c[1], r.c[1])) * ny;
    const double ez = static_cast<double>(fixed_delta(p.c[2], r.c[2])) * nz;
    disp2 = std::max(disp2, (ex * ex + ey * ey) + ez * ez);
  }
  if (rotation) {
    for (Index i = 0; i < s.n_owned; ++i) {
      const Vec3 dw = s.t[i] * (h * s.inv_inertia[i]);
      s.wh[i] = s.w[i] + dw;
      s.wp[i] = predict ? Vec3(s.wh[i] + dw) : s.wh[i];
    }
  }
  report.max_step = std::sqrt(max2);
  report.fastest = fastest >= 0 ? s.gid[fastest] : 0;
  report.max_displacement = std::sqrt(disp2);
}

Index kick(ParticleStore& s, double dt, bool rotation) {
  const double h = 0.5 * dt;
  bool finite = true;
  for (Index i = 0; i < s.n_owned; ++i) {
    s.v[i] = s.vh[i] + s.f[i] * (h * s.inv_mass[i]);
    finite &= std::isfinite(s.v[i].sum() + s.f[i].sum());
  }
  if (rotation) {
    for (Index i = 0; i < s.n_owned; ++i) {
      s.w[i] = s.wh[i] + s.t[i] * (h * s.inv_inertia[i]);
      finite &= std::isfinite(s.w[i].sum());
    }
  }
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
    const double x = s.v[i].sum() + s.f[i].sum() + s.w[i].sum();
    if (!std::isfinite(x)) return i;
  }
  return -1;
}

}  // namespace pardem
