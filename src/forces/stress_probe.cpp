// The stress probe's terms (stress_probe.hpp). Every loop runs over the whole batch (kBatch
// lanes, a constant trip count: vectorised), lanes not counted selected to 0.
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
// order: so the lanes are summed in doubles (8 columns, vectorised) and the batch's sum, an
// integer, is converted once.
constexpr double kMagic = 6755399441055744.0;  // 1.5 * 2^52
constexpr double kLimit = 140737488355328.0;   // 2^47

std::int64_t round_sum(const double* x, int nb, bool& overflow) {
  double sum = 0.0;
  int bad = 0;
  // (The reduction may be reordered: the terms are integers whose sums stay exact.)
#pragma omp simd reduction(+ : sum) reduction(| : bad)
  for (int l = 0; l < nb; ++l) {
    bad |= !(std::fabs(x[l]) < kLimit);
    sum += (std::min(std::max(x[l], -kLimit), kLimit) + kMagic) - kMagic;
  }
  if (bad) {  // (the sum may be NaN: not converted)
    overflow = true;
    return 0;
  }
  return static_cast<std::int64_t>(sum);
}

}  // namespace

// (Arithmetic masks, not branches: w = 0 or 1 per lane, so that every loop vectorises.)
void probe_batch(StressProbe& probe, int nb, const contact::BatchIn& in, const contact::BatchOut& out,
                 const Index* si, Index n_owned, bool friction) {
  alignas(64) double w[kBatch], x[kBatch];
  for (int l = 0; l < nb; ++l) w[l] = si[l] < n_owned ? probe.scale : 0.0;
  for (int a = 0; a < 3; ++a) {
    for (int l = 0; l < nb; ++l) x[l] = w[l] * (out.f[a][l] * in.d[a][l]);
    probe.sum[a] += round_sum(x, nb, probe.overflow);
  }
  if (!probe.stiffness) return;
  // k_ab = (kn - kt_l) nd_a nd_b + kt_l delta_ab d_a^2, kt_l = kt on sticking lanes (friction), else 0.
  alignas(64) double nd[3][kBatch], kt[kBatch], kn_t[kBatch];
  const double to_stiffness = probe.stiffness_scale / probe.scale;
  for (int l = 0; l < nb; ++l) {
    kt[l] = friction && out.sliding[l] == 0 ? probe.kt : 0.0;
    w[l] *= to_stiffness;
  }
  for (int l = 0; l < nb; ++l) kn_t[l] = probe.kn - kt[l];
  for (int a = 0; a < 3; ++a)
    for (int l = 0; l < nb; ++l) nd[a][l] = out.n[a][l] * in.d[a][l];
  static constexpr int kA[6] = {0, 1, 2, 0, 0, 1}, kB[6] = {0, 1, 2, 1, 2, 2};
  for (int c = 0; c < 6; ++c) {
    const int a = kA[c], b = kB[c];
    if (a == b) {
      for (int l = 0; l < nb; ++l) x[l] = w[l] * (kn_t[l] * nd[a][l] * nd[a][l] + kt[l] * in.d[a][l] * in.d[a][l]);
    } else {
      for (int l = 0; l < nb; ++l) x[l] = w[l] * (kn_t[l] * nd[a][l] * nd[b][l]);
    }
    probe.stiff[c] += round_sum(x, nb, probe.overflow);
  }
}

}  // namespace pardem
