#pragma once
// Velocity Verlet with a predicted velocity for the dissipative forces.
//   kick_drift:  vh = v + dt/2 a(t);  x += dt vh;  vp = vh + dt/2 a(t)  (= v + dt a(t))
//   forces at t + dt from x(t+dt): springs from positions, dashpots from vp, the tangential
//   spring increment from vh (mid-interval);
//   kick:        v = vh + dt/2 a(t+dt)
// Conservative forces: the standard second-order, time-reversible scheme. Dissipative forces:
// the Euler prediction vp differs from v(t+dt) by O(dt^2), so they too are second order, where
// the usual "forces from the half-step velocity" is first order (tests/integrate: error ratios).
// Positions are fixed-point fractions: the drift converts dt*vh with the box of the drift, then
// the box changes (affine remap; velocities are peculiar and unchanged).
// `predict = false` gives the usual DEM scheme of LAMMPS and LIGGGHTS instead (vp = vh: dashpots
// from the half-step velocity), first order in the dissipative terms; kept for comparison
// (job key time.integrator = "half-step", docs/accuracy.md).
#include "pardem/box/box.hpp"
#include "pardem/particles/particle_store.hpp"

namespace pardem {

struct MotionReport {
  double max_step = 0.0;          // largest |dt vh| this step
  double max_displacement = 0.0;  // largest distance from pos_ref, measured in box_next
};

// The owned particle that moved farthest in the last drift (for the diagnosis of a blow-up).
GlobalId fastest_particle(const ParticleStore& s, double dt);

// Drift in `box` (the box of this step), then report displacements in `box_next` (the box the
// particles follow affinely at the end of the step).
void kick_drift(ParticleStore& s, const Box& box, const Box& box_next, double dt, bool rotation, MotionReport& report,
                bool predict = true);
// Returns the index of the first owned particle whose new velocity or force is not finite, or -1.
Index kick(ParticleStore& s, double dt, bool rotation);
// Largest displacement of an owned particle since the last rebuild (pos_ref), in the given box.
double max_displacement(const ParticleStore& s, const Box& box);
// Index of the first owned particle with a non-finite velocity or force, or -1.
Index first_non_finite(const ParticleStore& s);

}  // namespace pardem
