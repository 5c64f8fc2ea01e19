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
#include "pardem/core/components.hpp"
#include "pardem/particles/particle_store.hpp"

#include <array>
#include <cmath>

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
// The kick of one owned particle at a time on the store's flat arrays (v = vh + dt/2 a, the same
// operations as kick()), given the particle's force fi (torque ti): kick() runs it over the
// particles, and the force copy-out fuses it into its own pass (compute_forces), where the force
// is still in registers. Each returns false if the new velocity (angular velocity) or the force is
// not finite; the sums are those of Vec3::sum(), in its order (overflow depends on it).
// The inverse mass (inertia) is divided where it is used: 1 / m, then the product of a stored
// inverse as before (h / m rounds differently); 16 bytes per particle less for a division.
struct ParticleKick {
  ParticleKick(ParticleStore& s, double dt)
      : h(0.5 * dt),
        v(components(s.v)),
        vh(components(s.vh)),
        m(s.mass.data()),
        w(components(s.w)),
        wh(components(s.wh)),
        in(s.inertia.data()) {}
  bool translation(size_t i, const double* fi) const {
    const std::array<double, 3> x = advance(v, vh, m, i, fi);
    return std::isfinite(((x[0] + x[1]) + x[2]) + ((fi[0] + fi[1]) + fi[2]));
  }
  bool rotation(size_t i, const double* ti) const {
    const std::array<double, 3> x = advance(w, wh, in, i, ti);
    return std::isfinite((x[0] + x[1]) + x[2]);
  }
  // out_i = half_i + g (h (1 / m_i)); the new values are returned from registers (reading them
  // back from the store made GCC add alias checks to the loop).
  std::array<double, 3> advance(double* out, const double* half, const double* mass, size_t i, const double* g) const {
    const double k = h * (1.0 / mass[i]);
    const std::array<double, 3> x = {half[3 * i] + g[0] * k, half[3 * i + 1] + g[1] * k, half[3 * i + 2] + g[2] * k};
    out[3 * i] = x[0];
    out[3 * i + 1] = x[1];
    out[3 * i + 2] = x[2];
    return x;
  }
  double h;
  double* v;
  const double *vh, *m;
  double* w;
  const double *wh, *in;
};

// Largest displacement of an owned particle since the last rebuild (pos_ref), in the given box.
double max_displacement(const ParticleStore& s, const Box& box);
// Index of the first owned particle with a non-finite velocity or force, or -1.
Index first_non_finite(const ParticleStore& s);

}  // namespace pardem
