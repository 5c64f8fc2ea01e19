// Two-particle collisions through the whole engine (job file, particle file, pair list, force
// kernel, integrator) against the analytic results of physics.md sections 1 and 7.
#include <gtest/gtest.h>

#include <cmath>

#include "../support/collision.hpp"

using namespace pardem;

namespace {

constexpr double kRho = 2000.0;
double mass(double a) { return kRho * 4.0 / 3.0 * M_PI * a * a * a; }

std::string body(double dt, double mu, double gamma_n, double gamma_t) {
  std::ostringstream s;
  s << test::paper_law(mu, gamma_n, gamma_t) << "[time]\ndt = " << dt
    << "\n[neighbors]\nskin = 0.05\n[[phase]]\nname = \"run\"\nkind = \"relax\"\nduration = 100.0\n";
  return s.str();
}

class TwoParticle : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::scratch_dir("two"); }
  std::string dir_;
};

}  // namespace

// Normal impact: tc = pi / sqrt(omega0^2 - eta^2) and e_n = exp(-eta tc) for several pairs and
// speeds; e_n does not depend on the impact speed.
TEST_F(TwoParticle, NormalImpactGivesAnalyticContactTimeAndRestitution) {
  const contact::LawParams law = contact::linear_law(1e5, 2e4, 100, 20, 0.1);
  const double pairs[][2] = {{1.0, 1.0}, {0.8, 0.8}, {1.2, 1.2}, {0.8, 1.2}};
  for (const auto& pr : pairs) {
    for (double speed : {0.01, 0.1}) {
      const auto timing = contact::normal_timing(law, mass(pr[0]), mass(pr[1]));
      const double dt = timing.tc / 2000.0;
      const double gap = 0.01;  // surface gap at the start
      const Vec3 d(pr[0] + pr[1] + gap, 0, 0);
      Comm comm;
      Simulation sim(comm,
                     test::particle_job(dir_, "normal", Vec3(20, 20, 20),
                                        test::pair_of(pr[0], pr[1], Vec3(10, 10, 10), d, Vec3(-speed / 2, 0, 0),
                                                      Vec3(speed / 2, 0, 0)),
                                        body(dt, 0.1, 100, 20)),
                     test::quiet_options());
      const test::Collision c = test::collide(sim, pr[0], pr[1]);
      const double en = -c.dv_after[0] / c.dv_before[0];
      EXPECT_NEAR(c.tc / timing.tc, 1.0, 2e-4) << "pair " << pr[0] << "," << pr[1] << " v " << speed;
      EXPECT_NEAR(en, timing.e_n, 1e-5) << "pair " << pr[0] << "," << pr[1] << " v " << speed;
      EXPECT_NEAR(c.dv_after[1], 0.0, 1e-15);
    }
  }
}

// Oblique impact of two equal spheres (physics.md section 7): tangential restitution
// beta = -v_ct'/v_ct against psi = v_ct / (mu v_n), reference table to 2e-3.
TEST_F(TwoParticle, ObliqueImpactReproducesTangentialRestitutionTable) {
  const double psi[] = {0.1, 1, 2, 3, 4, 5, 6, 8, 10, 20};
  const double beta_ref[] = {0.863, 0.837, 0.793, 0.724, 0.605, 0.395, 0.162, -0.128, -0.303, -0.651};
  const contact::LawParams law = contact::linear_law(1e5, 2e4, 100, 20, 0.1);
  const double tc = contact::normal_timing(law, mass(1), mass(1)).tc;
  const double vn = 1e-3;
  for (int k = 0; k < 10; ++k) {
    const double vt = psi[k] * 0.1 * vn;
    Comm comm;
    Simulation sim(comm,
                   test::particle_job(dir_, "oblique", Vec3(20, 20, 20),
                                      test::pair_of(1, 1, Vec3(10, 10, 10), Vec3(2.0 + 1e-5, 0, 0),
                                                    Vec3(-vn / 2, vt / 2, 0), Vec3(vn / 2, -vt / 2, 0)),
                                      body(tc / 4000.0, 0.1, 100, 20)),
                   test::quiet_options());
    const test::Collision c = test::collide(sim, 1, 1);
    const Vec3 n(1, 0, 0);
    const Vec3 vct = c.dv_after + n.cross(c.dw_after);  // contact-point relative velocity
    const double beta = -vct[1] / vt;
    EXPECT_NEAR(beta, beta_ref[k], 2e-3) << "psi = " << psi[k];
    if (getenv("PARDEM_TEST_VERBOSE")) printf("psi %5.1f beta %.5f ref %.3f\n", psi[k], beta, beta_ref[k]);
  }
}

// Sticking limit without tangential damping: beta = -cos(pi sqrt(3.5 kt/kn)) = 0.871 for kt/kn = 0.2
// (gamma_t = 0, large mu so the contact never slides).
TEST_F(TwoParticle, StickingLimitWithoutTangentialDamping) {
  const contact::LawParams law = contact::linear_law(1e5, 2e4, 0, 0, 10);
  const double tc = contact::normal_timing(law, mass(1), mass(1)).tc;
  const double vn = 1e-3, vt = 1e-4;
  Comm comm;
  Simulation sim(comm,
                 test::particle_job(dir_, "stick", Vec3(20, 20, 20),
                                    test::pair_of(1, 1, Vec3(10, 10, 10), Vec3(2.0 + 1e-5, 0, 0),
                                                  Vec3(-vn / 2, vt / 2, 0), Vec3(vn / 2, -vt / 2, 0)),
                                    body(tc / 4000.0, 10.0, 0, 0)),
                 test::quiet_options());
  const test::Collision c = test::collide(sim, 1, 1);
  const Vec3 vct = c.dv_after + Vec3(1, 0, 0).cross(c.dw_after);
  EXPECT_NEAR(-vct[1] / vt, -std::cos(M_PI * std::sqrt(3.5 * 0.2)), 2e-3);
  // No damping anywhere: kinetic energy (translation + rotation) is recovered.
  EXPECT_NEAR(-c.dv_after[0] / c.dv_before[0], 1.0, 1e-5);
}

// A contact that begins inside a time step grows its tangential spring only over the part of the
// step spent touching (contact::spring_step). Without that the spring starts with an error of
// O(v_t dt) that a sticking contact keeps, and beta is biased to first order in dt (2.5e-2 at
// tc/25, 1.3e-2 at tc/50, 6e-3 at tc/100). Here the sticking limit (no damping, no sliding) at
// coarse steps, beta averaged over where in a step the contact begins (each single impact has an
// O(dt) error of either sign from the force jumps at onset and separation; the mean is the bias
// a packing sees): the bias must stay at the 1e-3 level.
TEST_F(TwoParticle, StickingRestitutionIsUnbiasedAtCoarseSteps) {
  const contact::LawParams law = contact::linear_law(1e5, 2e4, 0, 0, 10);
  const double tc = contact::normal_timing(law, mass(1), mass(1)).tc;
  const double vn = 1e-3, vt = 1e-4;
  const double exact = -std::cos(M_PI * std::sqrt(3.5 * 0.2));
  auto mean_error = [&](double n_per_tc) {
    const double dt = tc / n_per_tc;
    const int phases = 32;
    double sum = 0;
    for (int k = 0; k < phases; ++k) {
      const double gap = 1e-5 + vn * dt * k / phases;  // shifts the onset inside a step
      Comm comm;
      Simulation sim(comm,
                     test::particle_job(dir_, "stick-coarse", Vec3(20, 20, 20),
                                        test::pair_of(1, 1, Vec3(10, 10, 10), Vec3(2.0 + gap, 0, 0),
                                                      Vec3(-vn / 2, vt / 2, 0), Vec3(vn / 2, -vt / 2, 0)),
                                        body(dt, 10.0, 0, 0)),
                     test::quiet_options());
      const test::Collision c = test::collide(sim, 1, 1);
      const Vec3 vct = c.dv_after + Vec3(1, 0, 0).cross(c.dw_after);
      sum += -vct[1] / vt - exact;
    }
    return sum / phases;
  };
  const double e25 = mean_error(25), e50 = mean_error(50), e100 = mean_error(100);
  if (getenv("PARDEM_TEST_VERBOSE")) printf("beta bias tc/25 %.3e tc/50 %.3e tc/100 %.3e\n", e25, e50, e100);
  EXPECT_LT(std::abs(e25), 2.5e-3);
  EXPECT_LT(std::abs(e50), 1e-3);
  EXPECT_LT(std::abs(e100), 1e-3);
}
