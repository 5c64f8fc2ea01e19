// The stress probe's terms (stress_probe.hpp): one vectorised pass over the batch's lanes for the
// three stress terms, one for the six stiffness terms; lanes not counted weigh 0.
#include "stress_probe.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace pardem {
namespace {

using contact::kBatch;

// Terms are rounded to integers by the magic-number addition: for abs(x) < 2^51,
// (x + 1.5 2^52) - 1.5 2^52 is x rounded to an integer (to nearest, even on ties: the same bits
// on every rank). Integers below 2^47 add exactly in doubles, 32 of them below 2^52, in any
// order: so the lanes are summed in doubles (reordered by `omp simd`, exactly) and the batch's
// sum, an integer, is converted once.
constexpr double kMagic = 6755399441055744.0;  // 1.5 * 2^52
constexpr double kLimit = 140737488355328.0;   // 2^47

}  // namespace

// (Arithmetic weights, not branches: w = scale or 0 per lane, so that the passes vectorise.)
void probe_batch(StressProbe& probe, int nb, const contact::BatchIn& in, const contact::BatchOut& out,
                 const Index* si, Index n_owned, bool friction, const double* kn_lane, const double* kt_lane) {
  alignas(64) double w[kBatch];
  for (int l = 0; l < nb; ++l) w[l] = si[l] < n_owned ? probe.scale : 0.0;
  // The three stress terms in one pass (one load of w, one loop's overhead).
  double s0 = 0.0, s1 = 0.0, s2 = 0.0;
  int bad = 0;
#pragma omp simd reduction(+ : s0, s1, s2) reduction(| : bad)
  for (int l = 0; l < nb; ++l) {
    const double x0 = w[l] * (out.f[0][l] * in.d[0][l]), x1 = w[l] * (out.f[1][l] * in.d[1][l]),
                 x2 = w[l] * (out.f[2][l] * in.d[2][l]);
    bad |= !(std::fabs(x0) < kLimit) | !(std::fabs(x1) < kLimit) | !(std::fabs(x2) < kLimit);
    s0 += (std::min(std::max(x0, -kLimit), kLimit) + kMagic) - kMagic;
    s1 += (std::min(std::max(x1, -kLimit), kLimit) + kMagic) - kMagic;
    s2 += (std::min(std::max(x2, -kLimit), kLimit) + kMagic) - kMagic;
  }
  if (bad) {  // (the sums may be NaN: not converted)
    probe.overflow = true;
    return;
  }
  probe.sum[0] += static_cast<std::int64_t>(s0);
  probe.sum[1] += static_cast<std::int64_t>(s1);
  probe.sum[2] += static_cast<std::int64_t>(s2);
  if (!probe.stiffness) return;
  // k_ab = (kn - kt_l) nd_a nd_b + kt_l delta_ab d_a^2, kt_l = kt on sticking lanes (friction),
  // nd_a = n_a d_a; the six a <= b in one pass.
  alignas(64) double kt[kBatch], kn[kBatch];
  for (int l = 0; l < nb; ++l) kt[l] = friction && out.sliding[l] == 0 ? (kt_lane ? kt_lane[l] : probe.kt) : 0.0;
  for (int l = 0; l < nb; ++l) kn[l] = kn_lane ? kn_lane[l] : probe.kn;
  const double to_stiffness = probe.stiffness_scale / probe.scale;
  double k[6] = {0, 0, 0, 0, 0, 0};
  double k0 = 0, k1 = 0, k2 = 0, k3 = 0, k4 = 0, k5 = 0;
  bad = 0;
#pragma omp simd reduction(+ : k0, k1, k2, k3, k4, k5) reduction(| : bad)
  for (int l = 0; l < nb; ++l) {
    const double c = w[l] * to_stiffness, kn_t = kn[l] - kt[l];
    const double n0 = out.n[0][l] * in.d[0][l], n1 = out.n[1][l] * in.d[1][l], n2 = out.n[2][l] * in.d[2][l];
    const double t[6] = {c * (kn_t * n0 * n0 + kt[l] * in.d[0][l] * in.d[0][l]),
                         c * (kn_t * n1 * n1 + kt[l] * in.d[1][l] * in.d[1][l]),
                         c * (kn_t * n2 * n2 + kt[l] * in.d[2][l] * in.d[2][l]),
                         c * (kn_t * n0 * n1), c * (kn_t * n0 * n2), c * (kn_t * n1 * n2)};
    double r[6];
    for (int q = 0; q < 6; ++q) {
      bad |= !(std::fabs(t[q]) < kLimit);
      r[q] = (std::min(std::max(t[q], -kLimit), kLimit) + kMagic) - kMagic;
    }
    k0 += r[0];
    k1 += r[1];
    k2 += r[2];
    k3 += r[3];
    k4 += r[4];
    k5 += r[5];
  }
  if (bad) {
    probe.overflow = true;
    return;
  }
  k[0] = k0, k[1] = k1, k[2] = k2, k[3] = k3, k[4] = k4, k[5] = k5;
  for (int q = 0; q < 6; ++q) probe.stiff[q] += static_cast<std::int64_t>(k[q]);
}

}  // namespace pardem
