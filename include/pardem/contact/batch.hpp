#pragma once
// Runs a per-contact law (a callable ContactIn -> ContactOut, e.g. LinearSpringDashpot) over a
// batch of touching pairs stored as structure of arrays. The law is inlined into the lane loop,
// which the compiler vectorises (the law is branch-free), so the expensive part of the force loop
// runs on SIMD lanes. Gathering the inputs and scattering the results stay in the caller (the
// scatter in list order, lane by lane, which keeps each particle's summation order canonical). A
// new law is one new callable; this file does not change. tests/contact/test_batch.cpp checks
// that a lane gives the bits of a scalar call.
#include <cstdint>

#include "pardem/contact/lane.hpp"

namespace pardem::contact {

constexpr int kBatch = 64;

struct BatchIn {
  alignas(64) double d[3][kBatch];  // branch vector x_i - x_j
  alignas(64) double r2[kBatch];
  alignas(64) double ai[kBatch], aj[kBatch];
  alignas(64) double dvp[3][kBatch];  // vp_i - vp_j (predicted)
  alignas(64) double dvh[3][kBatch];  // vh_i - vh_j (half step)
  alignas(64) double wpi[3][kBatch], wpj[3][kBatch], whi[3][kBatch], whj[3][kBatch];
  alignas(64) double xi[3][kBatch];  // tangential spring (updated in place)
};

struct BatchOut {
  alignas(64) double f[3][kBatch];  // force on i
  alignas(64) double ti[3][kBatch], tj[3][kBatch];
  alignas(64) double n[3][kBatch], ft[3][kBatch];
  alignas(64) double fn[kBatch], delta[kBatch];
  alignas(64) std::int64_t sliding[kBatch];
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

// The law is copied into a local (its parameters become registers: a load through the reference
// may not be speculated, and the branch around it would keep the loop scalar). `GCC ivdep`, not
// `omp simd`: omp simd privatises the lane's structs into per-lane arrays, which stops the loop
// from vectorising ("more than one data ref in stmt").
template <class Law>
void run_batch(const Law& law_in, int count, BatchIn& in, BatchOut& out) {
  const Law law = law_in;
#pragma GCC ivdep
  for (int l = 0; l < count; ++l) {
    const ContactOut o = law(load_lane<Law::kTangential>(in, l));
    store_lane<Law::kTangential>(o, l, in, out);
  }
}

}  // namespace pardem::contact
