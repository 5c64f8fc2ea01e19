// The stress servo against closed forms (docs/physics.md, "Stress control"): frictionless
// lattices of linear springs stay affine under any diagonal strain (every sphere is a centre of
// inversion), so their stress is a known function of the box and the servo must reach the box
// that function gives for the target. And after a step in the target the error decays by the
// predicted factor (1 - gain) per step, without overshoot.
#include <gtest/gtest.h>

#include <cmath>

#include "../support/scenes.hpp"
#include "pardem/run/phase_kind.hpp"

using namespace pardem;

namespace {

constexpr double kKn = 1e5, kRadius = 1.0;

const char* const kLaw =
    "[contact]\nkn = 1.0e5\nmu = 0.0\n[damping]\ntranslational = 200.0\n"
    "[time]\ndt_over_tc = 0.02\n[neighbors]\nskin = 0.1\n[output]\nevery = 50\n";

// Simple cubic, spacings d_a: sigma_xx = kn (2a - d_x) / (d_y d_z) (one contact per particle along x).
double sc_stress(double dx, double dy, double dz) { return kKn * (2 * kRadius - dx) / (dy * dz); }

// FCC of cubic cells c_a: sigma_xx = 2 kn c_x^2 / V_c (delta_xy / l_xy + delta_xz / l_xz), the 8
// xy-plane and 8 xz-plane neighbor pairs of a cell, l_xy = sqrt(c_x^2 + c_y^2) / 2.
double fcc_stress_xx(double cx, double cy, double cz) {
  auto term = [](double p, double q) {
    const double l = 0.5 * std::sqrt(p * p + q * q);
    return std::max(0.0, 2 * kRadius - l) / l;
  };
  return 2 * kKn * cx * cx / (cx * cy * cz) * (term(cx, cy) + term(cx, cz));
}

// The root of f on [lo, hi] (f changes sign there), to the last bits.
template <class F>
double bisect(F f, double lo, double hi) {
  const bool rising = f(hi) > f(lo);
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    ((f(mid) > 0) == rising ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

std::string phase(const std::string& text) { return "[[phase]]\n" + text + "\n"; }

}  // namespace

TEST(Servo, CubicLatticeReachesTheSpacingOfItsPressure) {
  const std::string dir = test::scratch_dir("servo-sc");
  const int n = 6;
  const double d0 = 1.99, d1 = 1.98;  // the pressure of spacing d1 is the target
  const double p = sc_stress(d1, d1, d1);
  const std::string body = std::string(kLaw) +
                           phase("name = \"press\"\nkind = \"isotropic\"\npressure = " + std::to_string(p) +
                                 "\nduration = 200.0\npressure_tolerance = 1e-10\nkinetic_ratio = 0.0\n"
                                 "max_strain_rate = 1.0");
  Comm comm;
  Simulation sim(comm, test::particle_job(dir, "sc", Vec3::Constant(n * d0), test::cubic_lattice(n, kRadius, d0), body),
                 test::quiet_options());
  sim.run();
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(sim.box().length(a) / n, d1, 1e-6 * d1) << "axis " << a;
  const Vec3 s = sim.engine().contact_stress_diagonal();
  EXPECT_TRUE(std::isnan(s[0]));  // the probe is off after the phase
  sim.engine().record_without_advancing();
  EXPECT_NEAR(sim.measure().pressure, p, 1e-9 * p);
}

// After a step of the target by 20 %, the error shrinks by (1 - gain) per window of
// `stress_every` steps on the affine response (lambda = 1 for the cubic lattice, whose axes do
// not couple to first order): below 1e-6 after ceil(ln(1e-6 / 0.2) / ln(1 - gain)) windows, never
// of the other sign (with n > 1 the reading lags a step and the servo adds the missed step's
// affine response: without it the ratio is not 1 - gain). Read at the windows' ends (the last
// probe's reading: of the step before the last with n > 1).
std::vector<double> window_errors(int every, double gain, int windows) {
  const std::string dir = test::scratch_dir("servo-step-" + std::to_string(every));
  const int n = 5;
  const double d0 = 1.99;
  const double p = 1.2 * sc_stress(d0, d0, d0);
  const std::string body = std::string(kLaw) +
                           phase("name = \"press\"\nkind = \"isotropic\"\npressure = " + std::to_string(p) +
                                 "\nduration = 10.0\ngain = " + std::to_string(gain) +
                                 "\nmax_strain_rate = 10.0\nstress_every = " + std::to_string(every));
  Comm comm;
  Simulation sim(comm, test::particle_job(dir, "step", Vec3::Constant(n * d0), test::cubic_lattice(n, kRadius, d0), body),
                 test::quiet_options());
  const PhasePlan& plan = sim.plan()[0];
  const Vec3 L0 = sim.box().lengths();
  auto driver = plan.kind->driver(plan, DriverStart{L0, L0, sim.derived().dt, sim.derived(), sim.job()});
  driver->begin(sim.engine());
  std::vector<double> error;
  for (int kk = 1; kk <= every * windows; ++kk) {
    sim.step(driver->at(kk, sim.engine()).lengths, false);
    if (kk % every == 0) error.push_back(sim.engine().contact_stress_diagonal()[0] / p - 1.0);
  }
  driver->end(sim.engine());
  return error;
}

TEST(Servo, StepInTheTargetSettlesAsPredicted) {
  const double gain = 0.5;
  const int predicted = static_cast<int>(std::ceil(std::log(1e-6 / 0.2) / std::log(1.0 - gain)));  // 18
  for (int every : {1, 10}) {
    const std::vector<double> error = window_errors(every, gain, predicted + 10);
    for (size_t k = 0; k < error.size(); ++k) EXPECT_LE(error[k], 1e-12) << "overshoot, window " << k + 1;
    EXPECT_LT(std::fabs(error[static_cast<size_t>(predicted) - 1]), 1e-6) << "every " << every;
    EXPECT_GT(std::fabs(error[static_cast<size_t>(predicted) - 4]), 1e-6) << "not faster than predicted";
    for (size_t k = 1; k < 12; ++k)
      EXPECT_NEAR(error[k] / error[k - 1], 1.0 - gain, 0.02) << "every " << every << ", window " << k + 1;
  }
}

// A driver rebuilt from its state() (as a restart rebuilds it from a checkpoint) continues to the
// same bits, also when it is cut while a reading is under way (after the probed step 19 and the
// window's last step 20, with windows of 10: the reading is the state's, not read again).
TEST(Servo, ARestoredDriverContinuesBitwiseWhileAReadingIsUnderWay) {
  const int n = 5, every = 10, steps = 45;
  const double d0 = 1.99, p = 1.2 * sc_stress(d0, d0, d0);
  const std::string body = std::string(kLaw) +
                           phase("name = \"press\"\nkind = \"isotropic\"\npressure = " + std::to_string(p) +
                                 "\nduration = 10.0\nmax_strain_rate = 10.0\nstress_every = " + std::to_string(every));
  auto run = [&](int cut) {
    const std::string dir = test::scratch_dir("servo-restore-" + std::to_string(cut));
    Comm comm;
    Simulation sim(comm, test::particle_job(dir, "cut", Vec3::Constant(n * d0), test::cubic_lattice(n, kRadius, d0), body),
                   test::quiet_options());
    const PhasePlan& plan = sim.plan()[0];
    const Vec3 L0 = sim.box().lengths();
    auto make = [&] { return plan.kind->driver(plan, DriverStart{L0, L0, sim.derived().dt, sim.derived(), sim.job()}); };
    auto driver = make();
    driver->begin(sim.engine());
    for (int kk = 1; kk <= steps; ++kk) {
      sim.step(driver->at(kk, sim.engine()).lengths, false);
      if (kk != cut) continue;
      const std::vector<double> state = driver->state(sim.engine());
      driver->end(sim.engine());
      driver = make();
      driver->restore(state);
      driver->begin(sim.engine());
    }
    driver->end(sim.engine());
    return sim.box().lengths();
  };
  const Vec3 whole = run(0);
  EXPECT_GT(std::fabs(whole[0] / (n * d0) - 1.0), 1e-4);  // (the servo moved the box)
  for (int cut : {19, 20, 21}) {
    const Vec3 L = run(cut);
    for (int a = 0; a < 3; ++a) EXPECT_EQ(L[a], whole[a]) << "cut after step " << cut << ", axis " << a;
  }
}

// Triaxial on an FCC lattice: the axial strain prescribed, the lateral stress held at its start
// value; the lateral cell edge b solves sigma_xx(b, b, c_z) = sigma_0 (closed form above).
TEST(Servo, FccLatticeUnderMixedControlFollowsTheClosedForm) {
  const std::string dir = test::scratch_dir("servo-fcc");
  const int n = 3;
  const double d = 1.99, c0 = d * std::sqrt(2.0), eps = 0.004;
  const double s0 = fcc_stress_xx(c0, c0, c0);
  const std::string common = "kind = \"triaxial\"\npressure = " + std::to_string(s0) +
                             "\naxial_strain = " + std::to_string(eps) + "\nmax_strain_rate = 1.0\nstrain_limit = 0.05\n";
  const std::string body = std::string(kLaw) + phase("name = \"load\"\n" + common + "duration = 20.0") +
                           phase("name = \"hold\"\n" + common + "duration = 20.0\nstrain_from = \"test\"");
  Comm comm;
  Simulation sim(comm,
                 test::particle_job(dir, "fcc", Vec3::Constant(n * c0), test::fcc_lattice(n, kRadius, d, 0.0), body),
                 test::quiet_options());
  sim.run();
  const double cz = c0 * (1 - eps);
  const double b = bisect([&](double x) { return fcc_stress_xx(x, x, cz) - s0; }, 0.95 * c0, 1.05 * c0);
  EXPECT_NEAR(sim.box().length(2) / n, cz, 1e-12 * cz);
  for (int a = 0; a < 2; ++a) EXPECT_NEAR(sim.box().length(a) / n, b, 1e-6 * b) << "axis " << a;
  // The lateral strain per axial strain: the lattice's closed-form ratio (about -0.3 here).
  const double ratio = (1 - sim.box().length(0) / (n * c0)) / eps, closed = (1 - b / c0) / eps;
  EXPECT_NEAR(ratio, closed, 1e-3 * std::fabs(closed));
  EXPECT_LT(closed, 0.0);  // it widens
}

// The probe's stiffness (summed in the force loop with each stress reading) is the affine
// stiffness of the recorded contacts, C_ab = (1/V) sum [kn (n_a d_a)(n_b d_b) + kt (delta_ab d_a^2 -
// (n_a d_a)(n_b d_b)) if sticking], here summed independently from the analysis's samples, in
// a frictional packing with sliding and sticking contacts; the probe's stress is the analysis's.
TEST(Servo, ProbeStiffnessAndStressAreTheContactSums) {
  const std::string dir = test::scratch_dir("servo-probe");
  const int n = 4;
  const double d = 1.97;
  const std::string body = test::paper_law(0.1) + "[time]\ndt_over_tc = 0.02\n[neighbors]\nskin = 0.1\n" +
                           phase("name = \"rest\"\nkind = \"relax\"\nduration = 1.0");
  Comm comm;
  Simulation sim(comm,
                 test::particle_job(dir, "probe", Vec3::Constant(n * d * std::sqrt(2.0)),
                                    test::fcc_lattice(n, kRadius, d, 0.3, 7), body),
                 test::quiet_options());
  for (int k = 0; k < 200; ++k) sim.step(sim.box().lengths() * (1.0 - 1e-5), false);  // shear the contacts
  Engine& e = sim.engine();
  e.watch_stress(true);
  e.request_probe(true);
  e.keep_samples(true);
  sim.step(sim.box().lengths(), true);
  const Mat3 C = e.contact_stiffness();
  const Vec3 s = e.contact_stress_diagonal();
  const auto& law = e.config().law;
  Mat3 ref = Mat3::Zero();
  Vec3 stress = Vec3::Zero();
  std::int64_t sliding = 0, sticking = 0;
  for (const ContactSample& c : e.tally().samples()) {  // (those this rank counts: lo owned)
    Vec3 nd;
    for (int a = 0; a < 3; ++a) nd[a] = c.n[a] * c.d[a];
    (c.sliding ? sliding : sticking)++;
    for (int a = 0; a < 3; ++a) {
      stress[a] += (c.fn * c.n[a] + c.ft[a]) * c.d[a];
      for (int b = 0; b < 3; ++b)
        ref(a, b) += law.kn * nd[a] * nd[b] + (c.sliding ? 0.0 : law.kt * ((a == b ? c.d[a] * c.d[a] : 0.0) - nd[a] * nd[b]));
    }
  }
  MPI_Allreduce(MPI_IN_PLACE, ref.data(), 9, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, stress.data(), 3, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, &sliding, 1, MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, &sticking, 1, MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
  ref /= sim.box().volume();
  stress /= sim.box().volume();
  EXPECT_GT(sliding, 0);
  EXPECT_GT(sticking, 0);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(s[a], stress[a], 1e-9 * std::fabs(stress[a])) << "axis " << a;
    for (int b = 0; b < 3; ++b) EXPECT_NEAR(C(a, b), ref(a, b), 1e-9 * ref(0, 0)) << a << b;
  }
  EXPECT_GT(C(0, 0), 2 * C(0, 1));  // diagonally dominant, as the gain bound assumes
  e.watch_stress(false);
}
