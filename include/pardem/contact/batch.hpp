#pragma once
// The contact law of linear_spring_dashpot.hpp over a batch of touching pairs in
// structure-of-arrays form: branch-free loops that the compiler vectorises (sticking and sliding
// are computed for every lane and selected), so the expensive part of the force loop runs on
// SIMD lanes. Gathering the inputs and scattering the results stay scalar in the caller, in list
// order, which keeps each particle's summation order canonical. tests/contact/test_batch.cpp
// checks it against the scalar law.
#include <cmath>
#include <cstdint>

#include "pardem/contact/linear_spring_dashpot.hpp"

namespace pardem::contact {

constexpr int kBatch = 64;

struct BatchIn {
  alignas(64) double d[3][kBatch];      // branch vector x_i - x_j
  alignas(64) double r2[kBatch];
  alignas(64) double ai[kBatch], aj[kBatch];
  alignas(64) double dvp[3][kBatch];    // vp_i - vp_j (predicted)
  alignas(64) double dvh[3][kBatch];    // vh_i - vh_j (half step)
  alignas(64) double wpi[3][kBatch], wpj[3][kBatch], whi[3][kBatch], whj[3][kBatch];
  alignas(64) double xi[3][kBatch];     // tangential spring (updated in place)
};

struct BatchOut {
  alignas(64) double f[3][kBatch];      // force on i
  alignas(64) double ti[3][kBatch], tj[3][kBatch];
  alignas(64) double n[3][kBatch], ft[3][kBatch];
  alignas(64) double fn[kBatch], delta[kBatch];
  alignas(64) std::int64_t sliding[kBatch];
};

template <bool Friction, bool Damping>
void contact_batch(const LawParams& p, double dt, int count, BatchIn& in, BatchOut& out) {
  const double kn = p.kn, kt = p.kt, gn = p.gamma_n, gt = p.gamma_t, mu = p.mu;
  const bool have_kt = kt > 0.0;
  const double inv_kt = have_kt ? 1.0 / kt : 0.0;  // one division per batch, not three per lane
#pragma omp simd
  for (int l = 0; l < count; ++l) {
    const double r = std::sqrt(in.r2[l]);
    const double inv_r = 1.0 / r;
    const double nx = in.d[0][l] * inv_r, ny = in.d[1][l] * inv_r, nz = in.d[2][l] * inv_r;
    const double delta = (in.ai[l] + in.aj[l]) - r;
    double fn = kn * delta;
    if constexpr (Damping) fn = fn - gn * ((in.dvp[0][l] * nx + in.dvp[1][l] * ny) + in.dvp[2][l] * nz);
    out.n[0][l] = nx; out.n[1][l] = ny; out.n[2][l] = nz;
    out.fn[l] = fn;
    out.delta[l] = delta;
    double fx = fn * nx, fy = fn * ny, fz = fn * nz;
    if constexpr (Friction) {
      const double li = in.ai[l] - 0.5 * delta, lj = in.aj[l] - 0.5 * delta;
      // Half-step tangential velocity of the contact point.
      const double sx = li * in.whi[0][l] + lj * in.whj[0][l];
      const double sy = li * in.whi[1][l] + lj * in.whj[1][l];
      const double sz = li * in.whi[2][l] + lj * in.whj[2][l];
      const double cx = in.dvh[0][l] + (ny * sz - nz * sy);
      const double cy = in.dvh[1][l] + (nz * sx - nx * sz);
      const double cz = in.dvh[2][l] + (nx * sy - ny * sx);
      const double cn = (nx * cx + ny * cy) + nz * cz;
      const double vhx = cx - nx * cn, vhy = cy - ny * cn, vhz = cz - nz * cn;
      // Spring into the tangent plane; its length restored when the projection shortened it
      // measurably (as in the scalar law).
      double xx = in.xi[0][l], xy = in.xi[1][l], xz = in.xi[2][l];
      const double ndx = (nx * xx + ny * xy) + nz * xz;
      const double xi2 = (xx * xx + xy * xy) + xz * xz;
      const double px = xx - nx * ndx, py = xy - ny * ndx, pz = xz - nz * ndx;
      const double pp = (px * px + py * py) + pz * pz;
      // Divisions and roots run on every lane with a safe operand, then the result is selected:
      // a conditional division would keep the loop scalar on SIMD sets without masks (AVX2).
      const bool rescale = (ndx != 0.0) & (ndx * ndx > 1e-12 * xi2);
      const double root = std::sqrt(xi2 / (pp > 0.0 ? pp : 1.0));
      const double scale = rescale ? (pp > 0.0 ? root : 0.0) : 1.0;
      // A new contact's spring grows only over the part of the step spent in contact
      // (spring_step of linear_spring_dashpot.hpp, written out).
      const double approach_dt = -((in.dvh[0][l] * nx + in.dvh[1][l] * ny) + in.dvh[2][l] * nz) * dt;
      const bool fresh = (xi2 == 0.0) & (approach_dt > delta);
      const double step = fresh ? delta / (fresh ? approach_dt : 1.0) * dt : dt;
      xx = px * scale + vhx * step;
      xy = py * scale + vhy * step;
      xz = pz * scale + vhz * step;
      double tx = -kt * xx, ty = -kt * xy, tz = -kt * xz;
      double vpx = 0.0, vpy = 0.0, vpz = 0.0;
      if constexpr (Damping) {
        const double ux = li * in.wpi[0][l] + lj * in.wpj[0][l];
        const double uy = li * in.wpi[1][l] + lj * in.wpj[1][l];
        const double uz = li * in.wpi[2][l] + lj * in.wpj[2][l];
        const double ex = in.dvp[0][l] + (ny * uz - nz * uy);
        const double ey = in.dvp[1][l] + (nz * ux - nx * uz);
        const double ez = in.dvp[2][l] + (nx * uy - ny * ux);
        const double en = (nx * ex + ny * ey) + nz * ez;
        vpx = ex - nx * en; vpy = ey - ny * en; vpz = ez - nz * en;
        tx = tx - gt * vpx; ty = ty - gt * vpy; tz = tz - gt * vpz;
      }
      const double limit = mu * (fn > 0.0 ? fn : 0.0);
      const double t2 = (tx * tx + ty * ty) + tz * tz;
      const bool slide = t2 > limit * limit;
      const double shrink = limit / std::sqrt(slide ? t2 : 1.0);  // (t2 > 0 whenever slide)
      const double factor = slide ? shrink : 1.0;
      const double sx2 = tx * factor, sy2 = ty * factor, sz2 = tz * factor;
      double rx, ry, rz;  // the spring that gives exactly the limited force
      if constexpr (Damping) {
        rx = -(sx2 + gt * vpx) * inv_kt; ry = -(sy2 + gt * vpy) * inv_kt; rz = -(sz2 + gt * vpz) * inv_kt;
      } else {
        rx = -sx2 * inv_kt; ry = -sy2 * inv_kt; rz = -sz2 * inv_kt;
      }
      // Selects, not branches, so that every instruction set vectorises the loop.
      const bool reset = slide & have_kt;  // (& not &&: no branch)
      in.xi[0][l] = reset ? rx : (slide ? 0.0 : xx);
      in.xi[1][l] = reset ? ry : (slide ? 0.0 : xy);
      in.xi[2][l] = reset ? rz : (slide ? 0.0 : xz);
      tx = sx2; ty = sy2; tz = sz2;
      out.ft[0][l] = tx; out.ft[1][l] = ty; out.ft[2][l] = tz;
      out.sliding[l] = slide ? 1 : 0;
      fx = fx + tx; fy = fy + ty; fz = fz + tz;
      const double mx = ny * tz - nz * ty, my = nz * tx - nx * tz, mz = nx * ty - ny * tx;
      out.ti[0][l] = -li * mx; out.ti[1][l] = -li * my; out.ti[2][l] = -li * mz;
      out.tj[0][l] = -lj * mx; out.tj[1][l] = -lj * my; out.tj[2][l] = -lj * mz;
    } else {
      out.ft[0][l] = 0.0; out.ft[1][l] = 0.0; out.ft[2][l] = 0.0;
      out.sliding[l] = 1;
    }
    out.f[0][l] = fx; out.f[1][l] = fy; out.f[2][l] = fz;
  }
}

}  // namespace pardem::contact
