// Hertz-Mindlin collisions of two spheres through the whole engine (job file, particle file, pair
// list, force kernel, integrator) against closed forms: the undamped Hertz contact time over three
// decades of impact speed, and a restitution that does not depend on the impact speed and equals
// the solution of the dimensionless damped Hertz equation (integrated here independently).
#include <gtest/gtest.h>

#include <cmath>

#include "../support/collision.hpp"

using namespace pardem;

namespace {

constexpr double kRho = 2000.0, kE = 1.0e7, kNu = 0.3;
double mass(double a) { return kRho * 4.0 / 3.0 * M_PI * a * a * a; }

std::string body(double dt, double e, double v, double mu) {
  std::ostringstream s;
  s << "[contact]\nmodel = \"hertz_mindlin\"\nyoungs_modulus = " << kE << "\npoisson_ratio = " << kNu
    << "\nrestitution = " << e << "\nimpact_speed = " << v << "\nmu = " << mu << "\n[time]\ndt = " << dt
    << "\n[neighbors]\nskin = 0.05\n[[phase]]\nname = \"run\"\nkind = \"relax\"\nduration = 1.0e6\n";
  return s.str();
}

// The head-on collision of spheres a0, a1 at relative speed v.
test::Collision head_on(const std::string& dir, double a0, double a1, double v, double e, double steps_per_tc) {
  contact::LawParams law;
  law.model = contact::Model::HertzMindlin;
  law.hertz = {kE, kNu, e, kRho};
  const double tc = contact::hertz_timing(law, mass(a0), mass(a1), a0, a1, v).tc;
  const double gap = 1e-3 * v * tc;  // touching within a few steps
  Comm comm;
  Simulation sim(comm,
                 test::particle_job(dir, "hertz", Vec3(20, 20, 20),
                                    test::pair_of(a0, a1, Vec3(10, 10, 10), Vec3(a0 + a1 + gap, 0, 0),
                                                  Vec3(-v / 2, 0, 0), Vec3(v / 2, 0, 0)),
                                    body(tc / steps_per_tc, e, v, 0.0)),
                 test::quiet_options());
  return test::collide(sim, a0, a1);
}

// The dimensionless damped Hertz impact: with delta = delta0 x and t = T tau (T^2 = m* / (k
// sqrt(delta0)), k = (4/3) E* sqrt(R*)), x'' = -x^(3/2) - c x^(1/4) x', c = -2 sqrt(5/6) beta
// sqrt(3/2), x(0) = 0, x'(0) = 1: no speed, radius or mass is left, so e = -x'(end) is the same for
// every impact. Classical RK4 to the return through x = 0.
double restitution_of_the_equation(double e_input) {
  const double l = std::log(e_input), beta = l / std::sqrt(l * l + M_PI * M_PI);
  const double c = -2.0 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(1.5);
  auto acc = [c](double x, double u) {
    const double xp = x > 0 ? x : 0.0;
    return -xp * std::sqrt(xp) - c * std::sqrt(std::sqrt(xp)) * u;
  };
  double x = 0, u = 1;
  const double h = 1e-5;
  for (int k = 0; k < 100000000; ++k) {
    const double k1x = u, k1u = acc(x, u);
    const double k2x = u + 0.5 * h * k1u, k2u = acc(x + 0.5 * h * k1x, u + 0.5 * h * k1u);
    const double k3x = u + 0.5 * h * k2u, k3u = acc(x + 0.5 * h * k2x, u + 0.5 * h * k2u);
    const double k4x = u + h * k3u, k4u = acc(x + h * k3x, u + h * k3u);
    const double xn = x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x), un = u + h / 6 * (k1u + 2 * k2u + 2 * k3u + k4u);
    if (k > 0 && xn <= 0) return -(u + (un - u) * x / (x - xn));
    x = xn;
    u = un;
  }
  return NAN;
}

class Hertz : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::scratch_dir("hertz"); }
  std::string dir_;
};

}  // namespace

// Undamped (e = 1): tc = 2.8683 (m*^2 / (R* E*^2 v))^(1/5) from v = 1e-3 to 1 (tc changes by 4x),
// equal and unequal pairs; the rebound speed equals the impact speed (no energy lost).
TEST_F(Hertz, ContactTimeFollowsTheClosedFormOverThreeDecadesOfSpeed) {
  const double pairs[][2] = {{1.0, 1.0}, {0.8, 1.2}};
  for (const auto& pr : pairs) {
    for (double v : {1e-3, 1e-2, 1e-1, 1.0}) {
      contact::LawParams law;
      law.model = contact::Model::HertzMindlin;
      law.hertz = {kE, kNu, 1.0, kRho};
      const double m = mass(pr[0]) * mass(pr[1]) / (mass(pr[0]) + mass(pr[1])), R = pr[0] * pr[1] / (pr[0] + pr[1]);
      const double es = kE / (2 * (1 - kNu * kNu));
      const double closed = 2.8683 * std::pow(m * m / (R * es * es * v), 0.2);
      const test::Collision c = head_on(dir_, pr[0], pr[1], v, 1.0, 2000.0);
      EXPECT_NEAR(c.tc / closed, 1.0, 2e-4) << "pair " << pr[0] << "," << pr[1] << " v " << v;
      EXPECT_NEAR(-c.dv_after[0] / c.dv_before[0], 1.0, 1e-6) << "v " << v;
      EXPECT_NEAR(c.dv_after[1], 0.0, 1e-15);
      if (getenv("PARDEM_TEST_VERBOSE"))
        printf("pair %.1f,%.1f v %g tc %.6g closed %.6g\n", pr[0], pr[1], v, c.tc, closed);
    }
  }
}

// Damped: the measured restitution is the same at every impact speed (to 1e-4 over three decades)
// and is the damped Hertz equation's; that equation in turn gives the job's restitution (the
// beta formula with sqrt(5/6), derived for the linear law, holds for Hertz to 1e-6: e 0.1 .. 0.9).
TEST_F(Hertz, RestitutionDoesNotDependOnTheImpactSpeed) {
  for (double e_in : {0.5, 0.9}) {
    const double e_ode = restitution_of_the_equation(e_in);
    EXPECT_NEAR(e_ode, e_in, 1e-5);
    for (double v : {1e-3, 1e-2, 1e-1, 1.0}) {
      const test::Collision c = head_on(dir_, 0.8, 1.2, v, e_in, 2000.0);
      const double e = -c.dv_after[0] / c.dv_before[0];
      EXPECT_NEAR(e, e_ode, 1e-4) << "e_input " << e_in << " v " << v;
      if (getenv("PARDEM_TEST_VERBOSE")) printf("e_input %.2f v %g e %.6f equation %.6f\n", e_in, v, e, e_ode);
    }
  }
}

// Oblique impacts of two equal spheres that slide throughout the contact: the tangential impulse is
// mu times the normal one, and the contact point's tangential velocity changes by 3.5 mu (1 + e) v_n
// (1/m_i + 1/m_j + a^2/I_i + a^2/I_j = 3.5 / m* for solid spheres), so beta = -v_ct'/v_ct =
// -1 + 3.5 (1 + e) / psi with psi = v_ct / (mu v_n): the large-angle branch of the published
// oblique-impact curves (physics.md section 7), with e measured on the same impact. Undamped, the
// Hertz-Mindlin contact follows it to 1e-4 (psi >= 10). Damped (e = 0.7), it lies below it, closer
// as psi grows: the Tsuji dashpot (~ delta^(1/4)) raises f_n, hence the Coulomb limit, at first
// touch faster than Mindlin's spring (~ delta^(3/2)) can follow, so the contact sticks for a while.
// Below psi of about 4 it sticks for part of the time in any case, far below the line. A slow
// impact (v_n = 1e-4) keeps the turn of the normal during the contact (v_t tc / 2a) small.
TEST_F(Hertz, SlidingObliqueImpactFollowsTheImpulseRatio) {
  const double vn = 1e-4, mu = 0.1;
  for (double e_in : {1.0, 0.7}) {
    contact::LawParams law;
    law.model = contact::Model::HertzMindlin;
    law.hertz = {kE, kNu, e_in, kRho};
    const double tc = contact::hertz_timing(law, mass(1), mass(1), 1, 1, vn).tc;
    double gap_before = INFINITY;
    for (double psi : {2.0, 10.0, 20.0, 40.0}) {
      const double vt = psi * mu * vn;
      Comm comm;
      Simulation sim(comm,
                     test::particle_job(dir_, "oblique", Vec3(20, 20, 20),
                                        test::pair_of(1, 1, Vec3(10, 10, 10), Vec3(2.0 + 1e-3 * vn * tc, 0, 0),
                                                      Vec3(-vn / 2, vt / 2, 0), Vec3(vn / 2, -vt / 2, 0)),
                                        body(tc / 4000.0, e_in, vn, mu)),
                     test::quiet_options());
      const test::Collision c = test::collide(sim, 1, 1);
      const Vec3 n(1, 0, 0);
      const Vec3 vct = c.dv_after + n.cross(c.dw_after);
      const double beta = -vct[1] / vt, e = -c.dv_after[0] / c.dv_before[0];
      const double line = -1.0 + 3.5 * (1.0 + e) / psi, gap = line - beta;
      EXPECT_NEAR(e, e_in, 1e-3);
      if (psi < 5) {
        EXPECT_GT(gap, 1.0) << "psi = " << psi;
      } else if (e_in == 1.0) {
        EXPECT_NEAR(gap, 0.0, 2e-4) << "psi = " << psi;
      } else {
        EXPECT_GT(gap, 0.0) << "psi = " << psi;
        EXPECT_LT(gap, 0.5 * gap_before) << "psi = " << psi;
      }
      gap_before = gap;
      if (getenv("PARDEM_TEST_VERBOSE"))
        printf("e %.1f psi %5.1f beta %.5f sliding line %.5f e %.5f\n", e_in, psi, beta, line, e);
    }
  }
}
