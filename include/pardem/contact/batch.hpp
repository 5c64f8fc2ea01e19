#pragma once
// Runs a per-contact law (a callable ContactIn -> ContactOut, e.g. LinearSpringDashpot) over a
// batch of touching pairs stored as structure of arrays. The law is inlined into the lane loop,
// which the compiler vectorises (the law is branch-free), so the expensive part of the force loop
// runs on SIMD lanes. Gathering the inputs and scattering the results stay in the caller (the
// scatter in list order, lane by lane, which keeps each particle's summation order canonical). A
// new law is one new callable; this file does not change. tests/contact/test_batch.cpp checks
// that a lane gives the bits of a scalar call.
#include <algorithm>
#include <cstdint>

#include "pardem/contact/lane.hpp"

namespace pardem::contact {

// Lanes per batch: 32 measured 1.7 % faster pair time than 64 (and 48) with the staged law, 16
// and 128 slower (docs/performance.md, issue 15 row (k)).
constexpr int kBatch = 32;

struct BatchIn {
  alignas(64) double d[3][kBatch];  // branch vector x_i - x_j
  alignas(64) double r2[kBatch];
  alignas(64) double ai[kBatch], aj[kBatch];
  alignas(64) double dvp[3][kBatch];  // vp_i - vp_j (predicted)
  alignas(64) double dvh[3][kBatch];  // vh_i - vh_j (half step)
  alignas(64) double wpi[3][kBatch], wpj[3][kBatch], whi[3][kBatch], whj[3][kBatch];
  alignas(64) double xi[3][kBatch];  // tangential spring (updated in place)
  alignas(64) double xr[3][kBatch], xo[kBatch];  // rolling and torsion springs (laws with kRolling)
};

struct BatchOut {
  alignas(64) double f[3][kBatch];  // force on i
  alignas(64) double ti[3][kBatch], tj[3][kBatch];
  alignas(64) double n[3][kBatch], ft[3][kBatch];
  alignas(64) double fn[kBatch], delta[kBatch];
  alignas(64) std::int64_t sliding[kBatch];
  // Between the stages of a tangential law (run_batch):
  alignas(64) double vt_p[3][kBatch];
  alignas(64) double proj[3][kBatch], scale[kBatch], xi2[kBatch], factor[kBatch];
};

// (Written out member by member: through a helper taking a reference to the array, GCC 12 does
// not vectorise the loop, "no vectype for stmt".)
// Lane l of a batch as the law's input (the tangential fields only for laws that read them:
// frictionless batches leave them unset).
template <bool Tangential>
__attribute__((always_inline)) inline ContactIn load_lane(const BatchIn& in, int l) {
  ContactIn c;
  c.d = L3{in.d[0][l], in.d[1][l], in.d[2][l]};
  c.r2 = in.r2[l];
  c.ai = in.ai[l];
  c.aj = in.aj[l];
  c.dvp = L3{in.dvp[0][l], in.dvp[1][l], in.dvp[2][l]};
  if constexpr (Tangential) {
    c.dvh = L3{in.dvh[0][l], in.dvh[1][l], in.dvh[2][l]};
    c.wpi = L3{in.wpi[0][l], in.wpi[1][l], in.wpi[2][l]};
    c.wpj = L3{in.wpj[0][l], in.wpj[1][l], in.wpj[2][l]};
    c.whi = L3{in.whi[0][l], in.whi[1][l], in.whi[2][l]};
    c.whj = L3{in.whj[0][l], in.whj[1][l], in.whj[2][l]};
    c.xi = L3{in.xi[0][l], in.xi[1][l], in.xi[2][l]};
  } else {
    c.dvh = c.wpi = c.wpj = c.whi = c.whj = c.xi = L3{0.0, 0.0, 0.0};
  }
  return c;
}

template <bool Tangential>
__attribute__((always_inline)) inline void store_lane(const ContactOut& o, int l, BatchIn& in, BatchOut& out) {
  out.f[0][l] = o.f.x;
  out.f[1][l] = o.f.y;
  out.f[2][l] = o.f.z;
  out.n[0][l] = o.n.x;
  out.n[1][l] = o.n.y;
  out.n[2][l] = o.n.z;
  out.ft[0][l] = o.ft.x;
  out.ft[1][l] = o.ft.y;
  out.ft[2][l] = o.ft.z;
  out.fn[l] = o.fn;
  out.delta[l] = o.delta;
  out.sliding[l] = o.sliding ? 1 : 0;
  if constexpr (Tangential) {
    out.ti[0][l] = o.ti.x;
    out.ti[1][l] = o.ti.y;
    out.ti[2][l] = o.ti.z;
    out.tj[0][l] = o.tj.x;
    out.tj[1][l] = o.tj.y;
    out.tj[2][l] = o.tj.z;
    in.xi[0][l] = o.xi.x;
    in.xi[1][l] = o.xi.y;
    in.xi[2][l] = o.xi.z;
  }
}

// A lane's normal part, kept in the batch's outputs between a law's stages.
__attribute__((always_inline)) inline void store_normal(const NormalPart& q, int l, BatchOut& out) {
  out.n[0][l] = q.n.x;
  out.n[1][l] = q.n.y;
  out.n[2][l] = q.n.z;
  out.delta[l] = q.delta;
  out.fn[l] = q.fn;
}
__attribute__((always_inline)) inline NormalPart load_normal(const BatchOut& out, int l) {
  NormalPart q;
  q.n = L3{out.n[0][l], out.n[1][l], out.n[2][l]};
  q.delta = out.delta[l];
  q.fn = out.fn[l];
  return q;
}

__attribute__((always_inline)) inline void store_rotation(const Rotation& rot, int l, BatchOut& out) {
  out.proj[0][l] = rot.proj.x;
  out.proj[1][l] = rot.proj.y;
  out.proj[2][l] = rot.proj.z;
  out.scale[l] = rot.scale;
  out.xi2[l] = rot.xi2;
}
__attribute__((always_inline)) inline Rotation load_rotation(const BatchOut& out, int l) {
  Rotation rot;
  rot.proj = L3{out.proj[0][l], out.proj[1][l], out.proj[2][l]};
  rot.scale = out.scale[l];
  rot.xi2 = out.xi2[l];
  return rot;
}
// (The grown spring replaces the old one in the inputs: the old one is not read again.)
__attribute__((always_inline)) inline void store_spring(const SpringPart& sp, int l, BatchIn& in, BatchOut& out) {
  in.xi[0][l] = sp.xi.x;
  in.xi[1][l] = sp.xi.y;
  in.xi[2][l] = sp.xi.z;
  out.ft[0][l] = sp.ft.x;
  out.ft[1][l] = sp.ft.y;
  out.ft[2][l] = sp.ft.z;
  out.vt_p[0][l] = sp.vt_p.x;
  out.vt_p[1][l] = sp.vt_p.y;
  out.vt_p[2][l] = sp.vt_p.z;
}
__attribute__((always_inline)) inline SpringPart load_spring(const BatchIn& in, const BatchOut& out, int l) {
  SpringPart sp;
  sp.xi = L3{in.xi[0][l], in.xi[1][l], in.xi[2][l]};
  sp.ft = L3{out.ft[0][l], out.ft[1][l], out.ft[2][l]};
  sp.vt_p = L3{out.vt_p[0][l], out.vt_p[1][l], out.vt_p[2][l]};
  return sp;
}

__attribute__((always_inline)) inline RollSprings load_roll(const BatchIn& in, int l) {
  return {L3{in.xr[0][l], in.xr[1][l], in.xr[2][l]}, in.xo[l]};
}
// The rolling stage's springs back to the inputs and its torques added to both torques.
__attribute__((always_inline)) inline void store_roll(const RollPart& r, int l, BatchIn& in, BatchOut& out) {
  in.xr[0][l] = r.springs.xr.x;
  in.xr[1][l] = r.springs.xr.y;
  in.xr[2][l] = r.springs.xr.z;
  in.xo[l] = r.springs.xo;
  out.ti[0][l] = out.ti[0][l] + r.t.x;
  out.ti[1][l] = out.ti[1][l] + r.t.y;
  out.ti[2][l] = out.ti[2][l] + r.t.z;
  out.tj[0][l] = out.tj[0][l] - r.t.x;
  out.tj[1][l] = out.tj[1][l] - r.t.y;
  out.tj[2][l] = out.tj[2][l] - r.t.z;
}

// The law is copied into a local (its parameters become registers: a load through the reference
// may not be speculated, and the branch around it would keep the loop scalar). `GCC ivdep`, not
// `omp simd`: omp simd privatises the lane's structs into per-lane arrays, which stops the loop
// from vectorising ("more than one data ref in stmt").
//
// A tangential law runs as its five stages (normal part, rotation of the spring, its growth and
// force, the Coulomb limit, the limited force and torques), each over the whole batch, passing
// their results through the batch's arrays. In one loop a lane's chain of dependent square roots
// and divisions was longer than the CPU's out-of-order window could overlap with the next lanes'
// work (llvm-mca, znver2: half the cycles waited on register dependencies); the stages are short
// loops whose iterations overlap: law_speed 13.7 -> 9.5 ns per contact on the AVX2 guest
// (docs/performance.md, issue 15 row (k)). The same operations on the same values: the bits of
// one call of the law (tests/contact/test_batch.cpp). Every stage's loop must vectorise: a bool in a
// stage's result, for one, keeps it scalar (tests/build/test_vectorised.py asks GCC).
template <class Law>
void run_batch(const Law& law_in, int count, BatchIn& in, BatchOut& out) {
  const Law law = law_in;
  if constexpr (Law::kTangential) {
#pragma GCC ivdep  // loop: stage
    for (int l = 0; l < count; ++l) store_normal(law.normal(load_lane<false>(in, l)), l, out);
#pragma GCC ivdep  // loop: stage
    for (int l = 0; l < count; ++l) store_rotation(law.rotate(load_lane<true>(in, l), load_normal(out, l)), l, out);
#pragma GCC ivdep  // loop: stage
    for (int l = 0; l < count; ++l)
      store_spring(law.spring(load_lane<true>(in, l), load_normal(out, l), load_rotation(out, l)), l, in, out);
#pragma GCC ivdep  // loop: stage
    for (int l = 0; l < count; ++l) {
      const Coulomb k = law.coulomb(out.fn[l], L3{out.ft[0][l], out.ft[1][l], out.ft[2][l]});
      out.factor[l] = k.factor;
      out.sliding[l] = k.slide;
    }
#pragma GCC ivdep  // loop: stage
    for (int l = 0; l < count; ++l) {
      const Coulomb k{out.factor[l], out.sliding[l]};
      store_lane<true>(law.limit(load_lane<false>(in, l), load_normal(out, l), load_spring(in, out, l), k), l, in, out);
    }
    if constexpr (Law::kRolling) {  // rolling and torsion resistance: a sixth stage
#pragma GCC ivdep  // loop: rolling
      for (int l = 0; l < count; ++l)
        store_roll(law.roll(load_lane<true>(in, l), load_normal(out, l), load_roll(in, l)), l, in, out);
    }
  } else {
#pragma GCC ivdep  // loop: frictionless
    for (int l = 0; l < count; ++l) store_lane<false>(law(load_lane<false>(in, l)), l, in, out);
  }
}

// Whether a lane of the batch may hold a new largest overlap ratio: the pair loop's test
// !(delta <= worst * min(a_i, a_j)) with the ratio so far (true for NaN too), one vectorised pass
// per batch; the in-order scatter then tracks the worst pair only in the rare batches that have
// one (the same pair and ratio as a test per lane).
inline bool may_exceed(double worst, int nb, const BatchIn& in, const BatchOut& out) {
  std::int64_t any = 0;
#pragma GCC ivdep  // loop: overlap
  for (int l = 0; l < nb; ++l) any |= !(out.delta[l] <= worst * std::min(in.ai[l], in.aj[l])) ? 1 : 0;
  return any != 0;
}

}  // namespace pardem::contact
