// Oblique impacts against the published benchmark curves (Chung & Ooi 2011, test 4; data and source
// in chung_ooi_test4.hpp), through the whole engine, for both contact laws.
//
// The benchmark is a sphere hitting a rigid plane; pardem-mpi has no walls, so the test collides
// two identical spheres whose relative velocity is the benchmark's impact velocity (each moves at
// half of it, in opposite senses). The two impacts are the same problem in other units of time:
// the pair has m* = m/2, R* = R/2, E* and G* halved, so its normal and tangential accelerations
// (f_n / m*, and S_t xi times 1/m_i + 1/m_j + a^2/I_i + a^2/I_j = 7/m against 3.5/m at the wall) are
// both the wall's divided by sqrt(2); S_t/S_n = 2(1 - nu)/(2 - nu), mu and e are the same. So the
// tangential restitution and the contact patch's rebound angle are the wall's, and the pair's
// tangential impulse is half the wall's: each sphere spins at half the wall's angular velocity.
//
// The linear law is run with the stiffness ratio of the benchmark's material, kt/kn = 2(1 - nu) /
// (2 - nu) (Di Renzo & Di Maio, Chem. Eng. Sci. 59 (2004) 525), kn giving Hertz's contact time at
// this speed, and the dashpots giving e = 0.98 in both directions.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "../support/collision.hpp"
#include "chung_ooi_test4.hpp"

using namespace pardem;
namespace co = pardem::test::chung_ooi;

namespace {

constexpr double kPi = 3.14159265358979323846;
// The pair's normal turns during the contact by about v_t tc / (2a), the wall's does not: with the
// benchmark's E that is 8e-3 rad at 85 degrees, enough to move 10 % of the tangential velocity into
// the normal one (e_n 0.88 instead of 0.98). The outcome of the impact does not depend on E (the
// dimensionless Hertz-Mindlin impact has only nu, mu and e), so the spheres are made stiffer, as
// the benchmark's rigid plane is in other codes' set-ups (YADE: 1000 times), until the turn is
// negligible: tc falls as E^(-2/5), and 1e6 times stiffer spheres turn the normal by 3e-5 rad (e_n
// 0.980 at every angle; 1e3 times gives the same curves to 1e-3 below 80 degrees).
constexpr double stiffening = 1.0e6;

double sphere_mass() { return co::kDensity * 4.0 / 3.0 * kPi * std::pow(co::kRadius, 3); }

// Hertz's contact time of the benchmark's pair at its speed.
double hertz_tc() {
  contact::LawParams law;
  law.model = contact::Model::HertzMindlin;
  law.hertz = {stiffening * co::kYoungs, co::kPoisson, co::kRestitution, co::kDensity};
  return contact::hertz_timing(law, sphere_mass(), sphere_mass(), co::kRadius, co::kRadius, co::kSpeed).tc;
}

enum class Law { HertzMindlin, Linear };

std::string body(Law law, double dt) {
  std::ostringstream s;
  s.precision(17);
  s << "[contact]\nmu = " << co::kMu << "\n";
  if (law == Law::HertzMindlin) {
    s << "model = \"hertz_mindlin\"\nyoungs_modulus = " << stiffening * co::kYoungs
      << "\npoisson_ratio = " << co::kPoisson << "\nrestitution = " << co::kRestitution
      << "\nimpact_speed = " << co::kSpeed << "\n";
  } else {
    // kn for Hertz's contact time (undamped: pi sqrt(m*/kn)), the same damping ratio zeta for the
    // normal and the tangential dashpot (gamma = 2 zeta sqrt(m* k)).
    const double mr = 0.5 * sphere_mass(), tc = hertz_tc();
    const double kn = mr * kPi * kPi / (tc * tc), kt = kn * 2.0 * (1.0 - co::kPoisson) / (2.0 - co::kPoisson);
    const double l = std::log(co::kRestitution), zeta = -l / std::sqrt(l * l + kPi * kPi);
    s << "kn = " << kn << "\nkt = " << kt << "\ngamma_n = " << 2.0 * zeta * std::sqrt(mr * kn)
      << "\ngamma_t = " << 2.0 * zeta * std::sqrt(mr * kt) << "\n";
  }
  s << "[time]\ndt = " << dt << "\n[neighbors]\nskin = 1.0e-4\n[[phase]]\nname = \"run\"\nkind = \"relax\"\n"
    << "duration = 1.0\n";
  return s.str();
}

// What the benchmark reports for one impact at `angle_deg` from the normal.
struct Rebound {
  double tangential_restitution, angular_velocity, rebound_angle_deg, normal_restitution;
};

Rebound impact(const std::string& dir, Law law, double angle_deg) {
  const double a = co::kRadius, tc = hertz_tc(), th = angle_deg * kPi / 180.0;
  const double vn = co::kSpeed * std::cos(th), vt = co::kSpeed * std::sin(th);
  Comm comm;
  // Sphere 0 on the +x side moving -x: the normal is +x, the incident tangential velocity +y.
  Simulation sim(
      comm,
      test::particle_job(dir, "oblique", Vec3(0.05, 0.05, 0.05),
                         test::pair_of(a, a, Vec3(0.025, 0.025, 0.025), Vec3(2 * a + 1e-3 * co::kSpeed * tc, 0, 0),
                                       Vec3(-vn / 2, vt / 2, 0), Vec3(vn / 2, -vt / 2, 0)),
                         body(law, tc / 2000.0), {"particles.density=4000.0"}),
      test::quiet_options());
  const test::Collision c = test::collide(sim, a, a);
  const Vec3 n(1, 0, 0);
  const Vec3 vct = c.dv_after + n.cross(c.dw_after);  // the contact points' relative velocity
  Rebound r;
  r.tangential_restitution = c.dv_after[1] / vt;
  // dw_after = a (w_0 + w_1) = 2 a w: the pair's spin w is half the wall's; friction turns it
  // about -z at the wall (the benchmark's sense, negative).
  r.angular_velocity = -2.0 * (c.dw_after[2] / (2.0 * a));
  r.rebound_angle_deg = std::atan(vct[1] / c.dv_after[0]) * 180.0 / kPi;
  r.normal_restitution = -c.dv_after[0] / c.dv_before[0];
  return r;
}

// Largest deviation from a curve over its points, and where.
struct Deviation {
  double worst = 0, at = 0;
  double normal_restitution = 0;  // the largest |e_n - e| over the impacts
};
// Points below `from_deg` are left out.
template <size_t K>
Deviation compare(const std::string& dir, Law law, const co::Point (&curve)[K], double Rebound::*what, const char* name,
                  double from_deg = 0) {
  Deviation d;
  for (const co::Point& p : curve) {
    if (p.angle_deg < from_deg) continue;
    const Rebound r = impact(dir, law, p.angle_deg);
    const double dev = r.*what - p.value;
    if (std::abs(dev) > std::abs(d.worst)) d.worst = dev, d.at = p.angle_deg;
    d.normal_restitution = std::max(d.normal_restitution, std::abs(r.normal_restitution - co::kRestitution));
    if (getenv("PARDEM_TEST_VERBOSE"))
      std::printf("%s %s angle %6.2f pardem %10.4f benchmark %10.4f (e_n %.4f)\n",
                  law == Law::Linear ? "linear" : "hertz", name, p.angle_deg, r.*what, p.value, r.normal_restitution);
  }
  return d;
}

// The three curves of one law, from `from_deg` on; the largest deviations printed.
struct Curves {
  Deviation et, w, th;
};
Curves compare_curves(const std::string& dir, Law law, double from_deg) {
  Curves c;
  c.et = compare(dir, law, co::kTangentialRestitution, &Rebound::tangential_restitution, "e_t", from_deg);
  c.w = compare(dir, law, co::kAngularVelocity, &Rebound::angular_velocity, "omega", from_deg);
  c.th = compare(dir, law, co::kReboundAngle, &Rebound::rebound_angle_deg, "theta", from_deg);
  std::printf(
      "%s from %.0f degrees, largest deviations: e_t %.4f at %.1f deg, omega %.2f rad/s at %.1f deg, "
      "rebound angle %.3f deg at %.1f deg\n",
      law == Law::Linear ? "linear" : "Hertz-Mindlin", from_deg, c.et.worst, c.et.at, c.w.worst, c.w.at, c.th.worst,
      c.th.at);
  return c;
}
constexpr double kLargestSpin = 616.5;  // |omega| at the benchmark curve's peak (rad/s)

class Oblique : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::scratch_dir("oblique"); }
  std::string dir_;
};

}  // namespace

// Within the digitising (about 1 % of each graph's range): e_t within 0.02, omega within 2 % of
// its largest value (12 rad/s), the rebound angle within 1.5 degrees, at all 13 angles of each
// curve; measured 0.012, 8.9 rad/s and 1.2 degrees (PARDEM_TEST_VERBOSE=1 prints each point).
TEST_F(Oblique, HertzMindlinFollowsTheBenchmarkCurves) {
  const Curves c = compare_curves(dir_, Law::HertzMindlin, 0.0);
  EXPECT_LT(std::abs(c.et.worst), 0.02);
  EXPECT_LT(std::abs(c.w.worst), 0.02 * kLargestSpin);
  EXPECT_LT(std::abs(c.th.worst), 1.5);
  for (const Deviation& d : {c.et, c.w, c.th}) EXPECT_LT(d.normal_restitution, 1e-3);  // the wall's problem
}

// The linear law with the material's stiffness ratio follows the curves from 10 degrees on less
// closely than Hertz-Mindlin (e_t within 0.035, omega within 5 % of its largest value, the rebound
// angle within 1.5 degrees; measured 0.031, 25 rad/s and 1.07 degrees). At 5 degrees it is another
// impact: the contact sticks throughout, and a constant kt/kn makes the tangential spring swing at
// sqrt(3.5 kt/kn) = 1.75 times the normal frequency, where Hertz-Mindlin's S_t grows from zero with
// S_n: e_t 0.81 against 0.95, omega -64 against -19 rad/s. That point is checked to be that far off.
TEST_F(Oblique, LinearLawFollowsTheBenchmarkCurvesFromTenDegrees) {
  const Curves c = compare_curves(dir_, Law::Linear, 9.0);
  EXPECT_LT(std::abs(c.et.worst), 0.035);
  EXPECT_LT(std::abs(c.w.worst), 0.05 * kLargestSpin);
  EXPECT_LT(std::abs(c.th.worst), 1.5);
  for (const Deviation& d : {c.et, c.w, c.th}) EXPECT_LT(d.normal_restitution, 1e-3);
  const Rebound at5 = impact(dir_, Law::Linear, co::kTangentialRestitution[0].angle_deg);
  EXPECT_LT(at5.tangential_restitution, co::kTangentialRestitution[0].value - 0.1);
}
