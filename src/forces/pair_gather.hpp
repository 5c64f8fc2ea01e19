#pragma once
// The pair loop's data movement (private to forces/): the packed particle records and sums, the
// gathers of touching pairs into a contact batch by 4 x 4 transposes, the scatter of the batch's
// results back to the particles in list order, and the prefetch of partners. Pure data movement:
// no arithmetic of the law happens here (contact/batch.hpp runs the law).
#include <cmath>

#include "pardem/contact/batch.hpp"
#include "pardem/core/components.hpp"
#include "pardem/forces/forces.hpp"
#include "pardem/integrate/verlet.hpp"

namespace pardem::pair_detail {

// The largest overlap ratio delta / min(a_i, a_j) so far, and the pair that has it.
__attribute__((always_inline)) inline void track_worst(double delta, double amin, GlobalId gi, GlobalId gj,
                                                       double& worst, ForceReport& report) {
  if (!(delta <= worst * amin)) {  // a new largest overlap ratio (also catches NaN)
    const double ratio = delta / amin;
    worst = std::isnan(ratio) ? INFINITY : ratio;
    report.worst_a = std::min(gi, gj);  // messages name the lower id first
    report.worst_b = std::max(gi, gj);
    report.worst_delta = delta;
  }
}

// The records of every particle (owned and ghosts), copied from the store's arrays: built once per
// evaluation (about 1.5 % of the pair time at N = 9261, measured by building them twice).
template <bool Friction>
const PackedParticle<Friction>* pack_particles(const ParticleStore& s, std::vector<PackedParticle<Friction>>& v) {
  const size_t n = static_cast<size_t>(s.size());
  if (v.size() < n) resize_sparingly(v, n);
  PackedParticle<Friction>* __restrict r = v.data();
  const std::uint64_t* __restrict pos = components(s.pos);
  const double* __restrict rad = s.radius.data();
  const double* __restrict vp = components(s.vp);
  const double* __restrict vh = components(s.vh);
  const double* __restrict wp = components(s.wp);
  const double* __restrict wh = components(s.wh);
  for (size_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) r[i].p[a] = pos[3 * i + a];
    r[i].a = rad[i];
    for (int a = 0; a < 3; ++a) r[i].vp[a] = vp[3 * i + a];
    if constexpr (Friction) {
      for (int a = 0; a < 3; ++a) {
        r[i].vh[a] = vh[3 * i + a];
        r[i].wp[a] = wp[3 * i + a];
        r[i].wh[a] = wh[3 * i + a];
      }
    }
  }
  return r;
}

// Every particle's sums at zero: with friction the store's records, which the loop adds to;
// frictionless the workspace's own (the store's torques stay as they were: never written).
template <bool Friction>
PackedSums<Friction>* zeroed_sums(ParticleStore& s, ForceWorkspace& work) {
  const size_t n = static_cast<size_t>(s.size());
  PackedSums<Friction>* __restrict r;
  if constexpr (Friction) {
    r = s.force_torque.data();
  } else {
    if (work.sums0.size() < n) resize_sparingly(work.sums0, n);
    r = work.sums0.data();
  }
  for (size_t i = 0; i < n; ++i) r[i] = PackedSums<Friction>{};
  return r;
}

// Four (two) doubles in one AVX (SSE) register: GCC vector extensions, lowered to two SSE2 halves
// without AVX. Their + and - are the scalar IEEE operations, element by element.
typedef double v4d __attribute__((vector_size(32), aligned(32), may_alias));
typedef double v2d __attribute__((vector_size(16), aligned(16), may_alias));

// Lanes l .. l+3 of three batch rows (x, y, z) as four per-lane vectors {x, y, z, 0}: a 4 x 4
// transpose with a zero fourth row, pure data movement. Per pair of lanes: {x x z z} (a 128-bit
// load and an insert) and {y y 0 0} (a load), then the two in-lane unpacks. (A transpose of
// 256-bit rows needs 4 cross-lane vperm2f128 more; LLVM 14's znver2 model also gives those a
// latency of 100 cycles.)
__attribute__((always_inline)) inline void transpose_lanes(const double* __restrict x, const double* __restrict y,
                                                           const double* __restrict z, v4d r[4]) {
  const v2d o = {0.0, 0.0};
  for (int h = 0; h < 2; ++h) {
    const v2d xh = *reinterpret_cast<const v2d*>(x + 2 * h), yh = *reinterpret_cast<const v2d*>(y + 2 * h);
    const v2d zh = *reinterpret_cast<const v2d*>(z + 2 * h);
    const v4d xz = __builtin_shufflevector(xh, zh, 0, 1, 2, 3);  // x0 x1 z0 z1
    const v4d yo = __builtin_shufflevector(yh, o, 0, 1, 2, 3);   // y0 y1 0 0
    r[2 * h] = __builtin_shufflevector(xz, yo, 0, 4, 2, 6);      // x0 y0 z0 0
    r[2 * h + 1] = __builtin_shufflevector(xz, yo, 1, 5, 3, 7);  // x1 y1 z1 0
  }
}

// Lane nb of the batch: the branch vector (computed by the distance test) and the spring.
__attribute__((always_inline)) inline void gather_geometry(int nb, size_t k, double dx, double dy, double dz, double r2,
                                                           const double* __restrict xi, contact::BatchIn& in) {
  in.d[0][nb] = dx;
  in.d[1][nb] = dy;
  in.d[2][nb] = dz;
  in.r2[nb] = r2;
  for (int a = 0; a < 3; ++a) in.xi[a][nb] = xi[3 * k + a];
}

// Lane nb of the batch: what the law reads of particles i and j (the lanes after the last full
// group of 4; gather_group does the others).
template <bool Friction>
__attribute__((always_inline)) inline void gather_lane(int nb, const PackedParticle<Friction>& pi,
                                                       const PackedParticle<Friction>& pj, contact::BatchIn& in) {
  in.ai[nb] = pi.a;
  in.aj[nb] = pj.a;
  for (int a = 0; a < 3; ++a) in.dvp[a][nb] = pi.vp[a] - pj.vp[a];
  if constexpr (Friction) {
    for (int a = 0; a < 3; ++a) {
      in.dvh[a][nb] = pi.vh[a] - pj.vh[a];
      in.whi[a][nb] = pi.wh[a];
      in.whj[a][nb] = pj.wh[a];
      in.wpi[a][nb] = pi.wp[a];
      in.wpj[a][nb] = pj.wp[a];
    }
  }
}

// Words w and w + 1 of four records r[0..3] as two columns {r0[w], r1[w], r2[w], r3[w]} (w even:
// 16-byte aligned): {r0 r0 r2 r2} and {r1 r1 r3 r3} (a load and an insert each), two unpacks.
__attribute__((always_inline)) inline void columns2(const double* const r[4], int w, v4d& c0, v4d& c1) {
  const v4d A = __builtin_shufflevector(*reinterpret_cast<const v2d*>(r[0] + w),
                                        *reinterpret_cast<const v2d*>(r[2] + w), 0, 1, 2, 3);
  const v4d B = __builtin_shufflevector(*reinterpret_cast<const v2d*>(r[1] + w),
                                        *reinterpret_cast<const v2d*>(r[3] + w), 0, 1, 2, 3);
  c0 = __builtin_shufflevector(A, B, 0, 4, 2, 6);
  c1 = __builtin_shufflevector(A, B, 1, 5, 3, 7);
}

// Lanes l .. l+3 of the batch (l a multiple of 4): what the law reads of particles i and j, from
// their records by 4 x 4 transposes (pure data movement), the velocity differences on 4 lanes at
// once (per lane the subtraction of gather_lane). Word by word pair (i's and j's columns together,
// each stored at once: few registers live).
template <bool Friction>
__attribute__((always_inline)) inline void gather_group(int l, const PackedParticle<Friction>* __restrict rec,
                                                        const Index* si, const Index* sj, contact::BatchIn& in) {
  constexpr int W = Friction ? 16 : 8;  // words 2 .. W-1: a, vp (, vh, wp, wh)
  static_assert(offsetof(PackedParticle<Friction>, a) == 3 * 8 && offsetof(PackedParticle<Friction>, vp) == 4 * 8,
                "a is word 3, vp words 4-6");
  if constexpr (Friction)
    static_assert(offsetof(PackedParticle<true>, vh) == 7 * 8 && offsetof(PackedParticle<true>, wp) == 10 * 8 &&
                      offsetof(PackedParticle<true>, wh) == 13 * 8,
                  "vh words 7-9, wp 10-12, wh 13-15");
  const double* ri[4];
  const double* rj[4];
  for (int q = 0; q < 4; ++q) {
    ri[q] = reinterpret_cast<const double*>(rec + si[l + q]);
    rj[q] = reinterpret_cast<const double*>(rec + sj[l + q]);
  }
  auto put = [&](double* row, v4d v) __attribute__((always_inline)) { *reinterpret_cast<v4d*>(row + l) = v; };
  // Word w's columns of i and j to the batch.
  auto word = [&](int w, v4d ci, v4d cj) __attribute__((always_inline)) {
    if (w == 3) {
      put(in.ai, ci);
      put(in.aj, cj);
    } else if (w >= 4 && w < 7) {
      put(in.dvp[w - 4], ci - cj);
    } else if constexpr (Friction) {
      if (w >= 7 && w < 10) {
        put(in.dvh[w - 7], ci - cj);
      } else if (w >= 10 && w < 13) {
        put(in.wpi[w - 10], ci);
        put(in.wpj[w - 10], cj);
      } else if (w >= 13) {
        put(in.whi[w - 13], ci);
        put(in.whj[w - 13], cj);
      }
    }
  };
#pragma GCC unroll 8
  for (int w = 2; w < W; w += 2) {
    v4d ci0, ci1, cj0, cj1;
    columns2(ri, w, ci0, ci1);
    columns2(rj, w, cj0, cj1);
    word(w, ci0, cj0);
    word(w + 1, ci1, cj1);
  }
}

// What the pair loop reads and writes of the higher member j of the entry kAhead places ahead
// (its packed record and its sums in the store: 2 or 3 cache lines), requested now. The partners
// are what misses the caches: the lower members and the list are read in memory order, which the hardware
// prefetcher follows, but j jumps (Morton order). Measured (docs/performance.md, median pair time,
// prefetch of the separate arrays): -27 % at N = 9261 and -49 % at N = 250047, where the state no
// longer fits the L3 and every miss waits for memory. A prefetch changes no value and cannot fault.
constexpr size_t kAhead = 16;
template <bool Friction, bool Sums = true>
__attribute__((always_inline)) inline void prefetch_partner(const Index* hi, size_t k, size_t npairs,
                                                            const PackedParticle<Friction>* rec,
                                                            const PackedSums<Friction>* acc) {
  if (k >= npairs) return;
  const size_t j = static_cast<size_t>(hi[k]);
  __builtin_prefetch(rec + j);
  if constexpr (Friction) __builtin_prefetch(reinterpret_cast<const char*>(rec + j) + 64);
  if constexpr (Sums) __builtin_prefetch(acc + j, 1);  // (no sums when inspecting)
}

// The sums to the store's records (with friction, acc is them: in place), with background damping
// of the owned particles after the contacts, so each particle's sum keeps its canonical order.
// With `kick`, each owned particle's kick follows its force and torque in the same pass, from the
// values in registers: one pass over the particles instead of two.
template <bool Friction>
bool copy_out(ParticleStore& s, PackedSums<Friction>* __restrict acc, const BackgroundDamping& bg, bool kick,
              double dt) {
  const size_t n = static_cast<size_t>(s.size()), nown = static_cast<size_t>(s.n_owned);
  ForceTorque* out;  // (based on acc with friction)
  if constexpr (Friction)
    out = acc;
  else
    out = s.force_torque.data();
  const double* __restrict vp = components(s.vp);
  const double* __restrict wp = components(s.wp);
  const double ct = bg.translational, cr = bg.rotational;
  const ParticleKick k(s, dt);
  bool finite = true;
  for (size_t i = 0; i < nown; ++i) {
    double fi[3], ti[3];
    for (int a = 0; a < 3; ++a) fi[a] = ct > 0.0 ? acc[i].f[a] - ct * vp[3 * i + a] : acc[i].f[a];
    for (int a = 0; a < 3; ++a) out[i].f[a] = fi[a];
    if (kick) finite &= k.translation(i, fi);
    if constexpr (Friction) {
      for (int a = 0; a < 3; ++a) ti[a] = cr > 0.0 ? acc[i].t[a] - cr * wp[3 * i + a] : acc[i].t[a];
      for (int a = 0; a < 3; ++a) out[i].t[a] = ti[a];
      if (kick) finite &= k.rotation(i, ti);
    }
  }
  if constexpr (!Friction)
    for (size_t i = nown; i < n; ++i)
      for (int a = 0; a < 3; ++a) out[i].f[a] = acc[i].f[a];
  return finite;
}

// Lanes l .. l+3 of the batch's results as per-lane {x, y, z, 0} vectors of the force and the two
// torques (frictionless: zero torques, unused), by transposes. Pure data movement.
template <bool Friction>
__attribute__((always_inline)) inline void lane_vectors(const contact::BatchOut& out, int l, v4d vf[4], v4d vti[4],
                                                        v4d vtj[4]) {
  transpose_lanes(out.f[0] + l, out.f[1] + l, out.f[2] + l, vf);
  if constexpr (Friction) {
    transpose_lanes(out.ti[0] + l, out.ti[1] + l, out.ti[2] + l, vti);
    transpose_lanes(out.tj[0] + l, out.tj[1] + l, out.tj[2] + l, vtj);
  } else {
    for (int q = 0; q < 4; ++q) vti[q] = vtj[q] = v4d{0.0, 0.0, 0.0, 0.0};
  }
}

// Lane l of three batch rows as one vector {x, y, z, 0} (the lanes after the last full group).
__attribute__((always_inline)) inline v4d lane_vector(const double (&row)[3][contact::kBatch], int l) {
  return v4d{row[0][l], row[1][l], row[2][l], 0.0};
}

// One lane's force and torques added to the padded sums of i and j, 4-wide (per component the
// additions of a scalar loop; the pads take 0 + 0). Not __restrict: lane l + 1's i may be lane l's j.
template <bool Friction>
__attribute__((always_inline)) inline void add_lane(PackedSums<Friction>* acc, Index i, Index j, v4d vf, v4d vti,
                                                    v4d vtj) {
  v4d* ai = reinterpret_cast<v4d*>(acc + i);
  v4d* aj = reinterpret_cast<v4d*>(acc + j);
  ai[0] = ai[0] + vf;
  aj[0] = aj[0] - vf;
  if constexpr (Friction) {
    ai[1] = ai[1] + vti;
    aj[1] = aj[1] + vtj;
  }
}

// Lane l of the batch as the analysis's record of the contact (recording evaluations only). Its
// spring is the lane's after this step (what the list gets, or would get when inspecting); without
// friction, the list's.
template <bool Friction>
inline ContactSample lane_sample(const contact::BatchIn& in, const contact::BatchOut& out, int l, Index i, Index j,
                                 const Vec3& listed) {
  return {i,
          j,
          Vec3(in.d[0][l], in.d[1][l], in.d[2][l]),
          Vec3(out.n[0][l], out.n[1][l], out.n[2][l]),
          Vec3(out.ft[0][l], out.ft[1][l], out.ft[2][l]),
          Friction ? Vec3(in.xi[0][l], in.xi[1][l], in.xi[2][l]) : listed,
          out.fn[l],
          out.delta[l],
          out.sliding[l] != 0};
}

}  // namespace pardem::pair_detail
