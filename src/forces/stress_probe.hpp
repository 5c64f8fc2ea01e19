#pragma once
// The stress probe's terms of one batch of the force loop (forces.hpp StressProbe). Private to
// forces/ (forces.cpp).
#include <cmath>
#include <cstdint>

#include "pardem/contact/batch.hpp"
#include "pardem/forces/forces.hpp"

namespace pardem {

// A term times its scale, truncated (the same bits on every rank); flags overflow.
inline std::int64_t probe_term(double x, StressProbe& probe) {
  constexpr double kLimit = 4611686018427387904.0 / contact::kBatch;  // 2^62 / kBatch: sums fit
  if (!(std::fabs(x) < kLimit)) {
    probe.overflow = true;
    return 0;
  }
  return static_cast<std::int64_t>(x);
}

// Lanes [0, nb) of a batch; lanes whose lower member (si) is a ghost are the owner's to count.
inline void probe_batch(StressProbe& probe, int nb, const contact::BatchIn& in, const contact::BatchOut& out,
                        const Index* si, Index n_owned, bool friction) {
  for (int a = 0; a < 3; ++a) {
    std::int64_t sum = 0;  // at most kBatch terms below 2^62 / kBatch each: no overflow
    for (int l = 0; l < nb; ++l)
      if (si[l] < n_owned) sum += probe_term(out.f[a][l] * in.d[a][l] * probe.scale, probe);
    probe.sum[a] += sum;
  }
  if (!probe.stiffness) return;
  static constexpr int kA[6] = {0, 1, 2, 0, 0, 1}, kB[6] = {0, 1, 2, 1, 2, 2};
  for (int l = 0; l < nb; ++l) {
    if (si[l] >= n_owned) continue;
    double nd[3];
    for (int a = 0; a < 3; ++a) nd[a] = out.n[a][l] * in.d[a][l];
    const bool sticking = friction && out.sliding[l] == 0;
    for (int c = 0; c < 6; ++c) {
      const int a = kA[c], b = kB[c];
      double k = probe.kn * nd[a] * nd[b];
      if (sticking) k += probe.kt * ((a == b ? in.d[a][l] * in.d[a][l] : 0.0) - nd[a] * nd[b]);
      probe.stiff[c] += probe_term(k * probe.stiffness_scale, probe);
    }
  }
}

}  // namespace pardem
