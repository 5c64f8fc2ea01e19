#pragma once
// Two spheres through the whole engine until they have touched and separated again: the contact
// time and the velocities after (tests/contact/test_two_particle.cpp, test_hertz.cpp).
#include <gtest/gtest.h>

#include "scenes.hpp"

namespace pardem::test {

struct Collision {
  double tc = 0;             // contact duration, from the interpolated zero crossings of the overlap
  Vec3 dv_before, dv_after;  // relative velocity v0 - v1
  Vec3 dw_after;             // a0 w0 + a1 w1 after (for the contact-point velocity)
};

// Runs until the pair has touched and separated again.
inline Collision collide(Simulation& sim, double a0, double a1) {
  Collision c;
  const Box box = sim.box();
  auto overlap = [&](const ParticleState& p0, const ParticleState& p1) {
    return a0 + a1 - box.separation(p0.pos, p1.pos).norm();
  };
  ParticleState p0 = state_of(sim, 0), p1 = state_of(sim, 1);
  c.dv_before = p0.v - p1.v;
  double prev = overlap(p0, p1), t_in = -1, t_prev = sim.time();
  for (int k = 0; k < 2000000; ++k) {
    sim.step(box.lengths(), false);
    p0 = state_of(sim, 0);
    p1 = state_of(sim, 1);
    const double now = overlap(p0, p1);
    const double t = sim.time();
    if (prev <= 0 && now > 0) t_in = t_prev + (t - t_prev) * (-prev) / (now - prev);
    if (t_in >= 0 && prev > 0 && now <= 0) {
      c.tc = t_prev + (t - t_prev) * prev / (prev - now) - t_in;
      c.dv_after = p0.v - p1.v;
      c.dw_after = a0 * p0.w + a1 * p1.w;
      return c;
    }
    prev = now;
    t_prev = t;
  }
  ADD_FAILURE() << "the particles never separated";
  return c;
}

}  // namespace pardem::test
