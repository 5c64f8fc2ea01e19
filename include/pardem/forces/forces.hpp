#pragma once
// The force loop: every pair of the list through the contact law, then background damping.
// The law (linear or Hertz-Mindlin, LawParams::model) and the scene's needs pick one compiled
// variant per call (no branches in the inner loop):
//   friction  (mu > 0): tangential springs, torques, rotation; off: normal force only;
//   damping   (gamma_n or gamma_t > 0; Hertz-Mindlin: restitution < 1): dashpots; off: springs only;
//   record    (output step): each touching pair goes to the analysis's sink, a chunk at a time;
//   inspect   (a measurement of the present state): only that, with forces, torques, springs
//             and contact states left as they were;
//   probe     (a stress servo's reading): the exact stress (and stiffness) sums of StressProbe.
// Variants give the same numbers as the general kernel with those terms set to zero.
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "pardem/box/box.hpp"
#include "pardem/core/memory.hpp"
#include "pardem/contact/linear_spring_dashpot.hpp"
#include "pardem/neighbors/pair_list.hpp"
#include "pardem/particles/particle_store.hpp"

namespace pardem {

struct BackgroundDamping {
  double translational = 0.0, rotational = 0.0;
};

// One touching pair at an output step.
struct ContactSample {
  Index lo, hi;
  Vec3 d;  // branch vector x_lo - x_hi
  Vec3 n;
  Vec3 ft;  // tangential force on lo
  Vec3 xi;  // tangential spring after this step
  double fn, delta;
  bool sliding;
};

// Receives the touching pairs of a recording evaluation in list order, a chunk at a time: the
// analysis folds them into its sums as they come (analysis/contact_tally.hpp), so no evaluation
// holds a sample per contact (128 bytes per touching pair: at N = 1e7 on 2 ranks, +1.6 GB per
// rank at each output step).
struct SampleSink {
  virtual ~SampleSink() = default;
  virtual void take(const ParticleStore& s, const ContactSample* c, size_t n) = 0;
};

// What an evaluation gives the analysis: nothing (sink null), each touching pair (the forces,
// torques and springs advance as in any evaluation), or each touching pair only (`inspect`).
struct Recording {
  SampleSink* sink = nullptr;
  bool inspect = false;
};

struct ForceReport {
  double max_overlap_ratio = 0.0;  // delta / min(a_i, a_j)
  GlobalId worst_a = 0, worst_b = 0;
  double worst_delta = 0.0;
  std::int64_t touching = 0;
  bool finite = true;  // after a fused kick: every owned particle's new velocity and force finite
};

// What a stress servo reads, summed by the force loop (on the evaluations it is asked for) over
// the touching pairs whose lower member this rank owns: the diagonal of the contact virial,
// sum f_a d_a (force on the lower member, branch lo - hi), and on request the affine stiffness
//   k_ab = kn (n_a d_a)(n_b d_b) + kt (delta_ab d_a^2 - (n_a d_a)(n_b d_b))  [the kt term: sticking]
// for a <= b. Each term is scaled and rounded to an integer and the integers are added exactly:
// the sum is the same bits whatever the order of the pairs and the split over ranks
// (src/forces/stress_probe.cpp).
__extension__ typedef __int128 ProbeSum;  // (GCC's 128-bit integer; __extension__: no -Wpedantic note)

struct StressProbe {
  double scale = 0.0;            // powers of two: a term times its scale stays near 2^42
  double stiffness_scale = 0.0;  // (Engine::watch_stress sets both from kn, kt and r_max)
  double kn = 0.0, kt = 0.0;     // of the law; kt only with friction (sliding contacts: no kt term)
  bool stiffness = false;        // sum the stiffness terms too (this evaluation)
  ProbeSum sum[3] = {0, 0, 0};   // units 1/scale
  ProbeSum stiff[6] = {0, 0, 0, 0, 0, 0};  // xx yy zz xy xz yz, units 1/stiffness_scale
  bool overflow = false;         // a term beyond 2^47 after scaling, or not finite
  void clear() {
    for (auto& x : sum) x = 0;
    for (auto& x : stiff) x = 0;
    overflow = false;
  }
};

struct KernelChoice {
  bool friction = true, damping = true;
  static KernelChoice general() { return {true, true}; }
  static KernelChoice for_scene(const contact::LawParams& p) {
    return {p.mu > 0.0, p.damped()};
  }
};

// What the force loop reads of one particle, packed into one record per particle and evaluation:
// a partner (the higher member of a pair, which jumps in memory) then costs one cache line
// (frictionless: position, radius, vp) or two (with friction: also vh, wp, wh) instead of one or
// two in each of up to six arrays. docs/performance.md (issue 15) has the measurement.
template <bool Friction>
struct alignas(64) PackedParticle {
  std::uint64_t p[3];  // fixed-point position
  double a;            // radius
  double vp[3];
  double unused;
};
template <>
struct alignas(64) PackedParticle<true> {
  std::uint64_t p[3];
  double a;
  double vp[3], vh[3], wp[3], wh[3];
};
static_assert(sizeof(PackedParticle<false>) == 64 && sizeof(PackedParticle<true>) == 128, "1 or 2 cache lines");

// The force loop's sums: with friction the store's records themselves (ParticleStore::force_torque:
// each particle's force and torque added in place); frictionless, records of their own, the force
// padded to 32 bytes {x, y, z, 0} (the scatter adds it 4-wide; the pad takes 0 + 0 and is never
// read), copied to the store after the loop: the store's 64-byte records in the scatter made the
// frictionless pair loop slower (docs/performance.md, "Steady memory").
struct alignas(32) ForceSum {
  double f[3];
  double pad_f;
};
static_assert(sizeof(ForceSum) == 32, "half a cache line");
template <bool Friction>
using PackedSums = std::conditional_t<Friction, ForceTorque, ForceSum>;

// The force loop's per-evaluation scratch, kept between calls so that it is allocated once (it
// grows with the store: 128 bytes per particle with friction, 96 without, owned or ghost).
struct ForceWorkspace {
  std::vector<PackedParticle<false>> particles0;
  std::vector<PackedParticle<true>> particles1;
  std::vector<ForceSum> sums0;  // (frictionless only)
  size_t bytes() const { return bytes_of(particles0) + bytes_of(particles1) + bytes_of(sums0); }
  template <bool Friction>
  std::vector<PackedParticle<Friction>>& particles() {
    if constexpr (Friction)
      return particles1;
    else
      return particles0;
  }
};

// Zeroes f and t of every particle, adds all pair forces, then background damping of the owned
// particles. `rec.sink` (may be null) receives the touching pairs; with `rec.inspect` nothing
// else changes (no forces, torques, springs or contact states are written: kick must be false).
// The tangential springs grow by the half-step relative velocity times dt (0: evaluate the
// present state without advancing it).
// `work` is the loop's scratch (packed records), reused between calls. `kick`: the end-of-step
// kick with the same dt (integrate/verlet.hpp) follows each owned particle's force in the same
// pass, and report.finite says what kick() would have returned.
void compute_forces(ParticleStore& s, PairList& list, const Box& box, const contact::LawParams& law,
                    const BackgroundDamping& bg, double dt, bool kick, KernelChoice kernel, ForceWorkspace& work,
                    Recording rec, ForceReport& report, StressProbe* probe = nullptr);

}  // namespace pardem
