#pragma once
// The force loop: every pair of the list through the contact law, then background damping.
// The scene's needs pick one compiled variant per call (no branches in the inner loop):
//   friction  (mu > 0): tangential springs, torques, rotation; off: normal force only;
//   damping   (gamma_n or gamma_t > 0): dashpot terms; off: springs only;
//   record    (output step): each touching pair's force is kept for the analysis.
// Variants give the same numbers as the general kernel with those terms set to zero.
#include <cstdint>
#include <vector>

#include "pardem/box/box.hpp"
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

struct ForceReport {
  double max_overlap_ratio = 0.0;  // delta / min(a_i, a_j)
  GlobalId worst_a = 0, worst_b = 0;
  double worst_delta = 0.0;
  std::int64_t touching = 0;
};

struct KernelChoice {
  bool friction = true, damping = true;
  static KernelChoice general() { return {true, true}; }
  static KernelChoice for_scene(const contact::LawParams& p) {
    return {p.mu > 0.0, p.gamma_n > 0.0 || p.gamma_t > 0.0};
  }
};

// Zeroes f and t of every particle, adds all pair forces, then background damping of the owned
// particles. `samples` (may be null) receives the touching pairs. The tangential springs grow by
// the half-step relative velocity times dt (0: evaluate the present state without advancing it).
void compute_forces(ParticleStore& s, PairList& list, const Box& box, const contact::LawParams& law,
                    const BackgroundDamping& bg, double dt, KernelChoice kernel, std::vector<ContactSample>* samples,
                    ForceReport& report);

}  // namespace pardem
