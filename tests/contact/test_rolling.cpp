// Rolling and torsion resistance (contact/rolling_torsion.hpp) through the whole engine, on a ring
// of four equal spheres in a periodic box: each touches its two neighbours with the same overlap,
// so the normal forces balance and the spheres stay put while they turn. They spin alternately at
// +w0 and -w0 about one axis (about n: torsion; across it: rolling, with no sliding at the contact
// points, whose tangential velocities cancel). With the tangential force switched off in practice
// (mu = 1e-12: the test isolates the new torques), the ring is four rotors coupled by springs of
// constant c = k R*^2 (torque per unit relative angle) in its alternating mode, Omega^2 = 4 c / I,
// so each rate is w0 cos(Omega t): below the limit the torque follows the spring, and without
// dashpots the energy is kept (the rate is -w0 at t = pi / Omega). At the limit the torque of each
// contact is mu R* f_n: each sphere's rate falls at 2 mu R* f_n / I.
#include <gtest/gtest.h>

#include <cmath>

#include "../support/scenes.hpp"

using namespace pardem;

namespace {

constexpr double kRho = 2000.0, kA = 1.0, kDelta = 0.01, kKn = 1e5;
const double kMass = kRho * 4.0 / 3.0 * M_PI, kI = 0.4 * kMass, kR = 0.5;  // R* of two unit spheres

std::string body(double dt, const std::string& resistance) {
  std::ostringstream s;
  s << "[contact]\nkn = " << kKn << "\nkt = 2.0e4\nmu = 1.0e-12\n" << resistance << "[time]\ndt = " << dt
    << "\n[neighbors]\nskin = 0.05\n[[phase]]\nname = \"run\"\nkind = \"relax\"\nduration = 1.0e6\n";
  return s.str();
}

// The ring: spheres at x = s/2 + k s in a box of 4 s (s = 2a - delta), spinning at +-w0.
constexpr int kRing = 4;
const double kSpacing = 2 * kA - kDelta;
std::vector<io::ParticleRecord> ring(const Vec3& w0) {
  std::vector<io::ParticleRecord> p(kRing);
  for (int k = 0; k < kRing; ++k) {
    p[k].id = static_cast<GlobalId>(k);
    p[k].radius = kA;
    p[k].x = Vec3(0.5 * kSpacing + k * kSpacing, 10, 10);
    p[k].w = (k % 2 ? -1.0 : 1.0) * w0;
  }
  return p;
}

class Rolling : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::scratch_dir("rolling"); }
  std::string dir_;
};

// Spun about `axis` with springs of stiffness k: the first minimum of the rate is at pi / Omega
// and its value is -w0 (energy kept); the total angular momentum stays zero; no force.
void oscillates(const std::string& dir, const Vec3& axis, const std::string& resistance, double k) {
  const double omega = std::sqrt(4.0 * k * kR * kR / kI), w0 = 1e-3;
  const double dt = M_PI / omega / 2000.0;
  Comm comm;
  Simulation sim(comm, test::particle_job(dir, "ring", Vec3(kRing * kSpacing, 20, 20), ring(w0 * axis),
                                          body(dt, resistance)),
                 test::quiet_options());
  const Box box = sim.box();
  double prev = w0, t_min = -1, w_min = 0;
  for (int step = 0; step < 4000 && t_min < 0; ++step) {
    sim.step(box.lengths(), false);
    const double w = test::state_of(sim, 0).w.dot(axis);
    if (w > prev && step > 10) {  // the minimum was the step before
      t_min = sim.time() - dt;
      w_min = prev;
    }
    prev = w;
  }
  ASSERT_GT(t_min, 0) << "no minimum of the rate";
  EXPECT_NEAR(t_min * omega / M_PI, 1.0, 2e-3);  // (the minimum is found to one step: 5e-4)
  EXPECT_NEAR(w_min / w0, -1.0, 1e-5);
  Vec3 L = Vec3::Zero();
  for (int id = 0; id < kRing; ++id) L += kI * test::state_of(sim, id).w;
  EXPECT_NEAR(L.norm() / (kI * w0), 0.0, 1e-12);
  const ParticleState p = test::state_of(sim, 1);
  EXPECT_LT(p.v.norm(), 1e-12) << "a couple: no force";
}

}  // namespace

TEST_F(Rolling, TorsionSpringTurnsTheRingBackAndForth) {
  oscillates(dir_, Vec3(1, 0, 0), "torsion_stiffness = 2.0e4\ntorsion_friction = 1.0e6\n", 2e4);
}

TEST_F(Rolling, RollingSpringTurnsTheRingBackAndForth) {
  oscillates(dir_, Vec3(0, 0, 1), "rolling_stiffness = 2.0e4\nrolling_friction = 1.0e6\n", 2e4);
}

// At the limit: each sphere's rate falls at 2 mu R* f_n / I (f_n = kn delta), for rolling and for
// torsion; its torque is exactly the two contacts' limits.
TEST_F(Rolling, AtTheLimitTheTorqueIsMuRStarFn) {
  const double mu_r = 0.01, w0 = 0.5, fn = kKn * kDelta;
  for (const auto& [axis, keys] : {std::pair<Vec3, std::string>{Vec3(0, 0, 1), "rolling"},
                                   std::pair<Vec3, std::string>{Vec3(1, 0, 0), "torsion"}}) {
    const std::string resistance = keys + "_stiffness = 2.0e4\n" + keys + "_friction = " + std::to_string(mu_r) + "\n";
    const double dt = 1e-3;
    Comm comm;
    Simulation sim(comm, test::particle_job(dir_, "limit", Vec3(kRing * kSpacing, 20, 20), ring(w0 * axis),
                                            body(dt, resistance)),
                   test::quiet_options());
    const Box box = sim.box();
    for (int step = 0; step < 20; ++step) sim.step(box.lengths(), false);  // the springs reach the limit
    const double w1 = test::state_of(sim, 0).w.dot(axis), t1 = sim.time();
    for (int step = 0; step < 200; ++step) sim.step(box.lengths(), false);
    const double w2 = test::state_of(sim, 0).w.dot(axis), t2 = sim.time();
    const double rate = (w1 - w2) / (t2 - t1), expected = 2.0 * mu_r * kR * fn / kI;
    EXPECT_NEAR(rate / expected, 1.0, 1e-9) << keys;
    EXPECT_NEAR(test::state_of(sim, 0).t.dot(axis) / (-2.0 * mu_r * kR * fn), 1.0, 1e-9) << keys;
  }
}
