// The time integrator: its order (stated in integrate/verlet.hpp: second order, dissipative forces
// included), momentum conservation, and energy conservation without damping.
#include <gtest/gtest.h>

#include <cmath>

#include "../support/scenes.hpp"

using namespace pardem;

namespace {

// A compressed 4 x 4 x 4 lattice (overlap 0.01) with small random velocities: every contact
// stays closed, so the dynamics is smooth (linear springs, dashpots, sticking friction, rotation)
// and the global error shows the scheme's order without contact-onset kinks.
io::Job lattice_job(const std::string& dir, const std::string& name, double dt, double mu, double gamma_n,
                    double gamma_t, double bt, double br, double speed, double delta = 0.01,
                    const char* integrator = "predictor") {
  std::ostringstream s;
  s << test::paper_law(mu, gamma_n, gamma_t) << "[damping]\ntranslational = " << bt << "\nrotational = " << br
    << "\n[time]\ndt = " << dt << "\nintegrator = \"" << integrator << "\""
    << "\n[neighbors]\nskin = 0.1\n[[phase]]\nname = \"run\"\nkind = \"relax\"\nduration = 100.0\n";
  const double d = 2.0 - delta;
  return test::particle_job(dir, name, Vec3(4 * d, 4 * d, 4 * d), test::cubic_lattice(4, 1.0, d, speed), s.str());
}

std::vector<ParticleState> run_steps(Simulation& sim, int steps) {
  const Vec3 L = sim.box().lengths();
  for (int k = 0; k < steps; ++k) sim.step(L, false);
  return sim.gather_state();
}

double max_velocity_difference(const std::vector<ParticleState>& a, const std::vector<ParticleState>& b) {
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, (a[i].v - b[i].v).norm() + (a[i].w - b[i].w).norm());
  return m;
}

}  // namespace

// Positions and velocities at a fixed time converge at second order with dt, with every
// dissipative term switched on (normal and tangential dashpots, background damping).
TEST(Integrator, SecondOrderWithDissipativeForces) {
  const std::string dir = test::scratch_dir("order");
  const double tc = 0.6431;  // mean pair, r = 1
  const double t_end = 5.0 * tc;
  auto run = [&](int per_tc) {  // exactly 5 per_tc steps of dt = t_end / (5 per_tc)
    Comm comm;
    Simulation sim(comm, lattice_job(dir, "order", t_end / (5 * per_tc), 10.0, 100, 20, 100, 20, 1e-4),
                   test::quiet_options());
    return std::make_pair(run_steps(sim, 5 * per_tc), sim.box());
  };
  const auto [ref, box] = run(2560);
  double ex[4], ev[4];
  const int per_tc[4] = {20, 40, 80, 160};
  for (int k = 0; k < 4; ++k) {
    const auto s = run(per_tc[k]).first;
    ex[k] = test::max_distance(box, s, ref);
    ev[k] = max_velocity_difference(s, ref);
  }
  for (int k = 0; k + 1 < 4; ++k) {
    EXPECT_NEAR(ex[k] / ex[k + 1], 4.0, 0.6) << "position error ratio at dt = tc/" << per_tc[k];
    EXPECT_NEAR(ev[k] / ev[k + 1], 4.0, 0.6) << "velocity error ratio at dt = tc/" << per_tc[k];
  }
  if (getenv("PARDEM_TEST_VERBOSE"))
    for (int k = 0; k < 4; ++k)
      printf("dt = tc/%d: position error %.3e, velocity error %.3e\n", per_tc[k], ex[k], ev[k]);
}

// The usual DEM scheme (dashpots from the half-step velocity: time.integrator = "half-step", as in
// LAMMPS and LIGGGHTS) converges at first order with the same dissipation: the error halves.
TEST(Integrator, HalfStepDashpotsAreFirstOrder) {
  const std::string dir = test::scratch_dir("order-half");
  const double t_end = 5.0 * 0.6431;
  // Strong (still underdamped: eta/omega0 = 0.024) dissipation, so that its error dominates.
  auto run = [&](int per_tc, const char* integrator) {
    Comm comm;
    Simulation sim(comm,
                   lattice_job(dir, "order", t_end / (5 * per_tc), 10.0, 1000, 200, 1000, 200, 1e-4, 0.01, integrator),
                   test::quiet_options());
    return std::make_pair(run_steps(sim, 5 * per_tc), sim.box());
  };
  const auto [ref, box] = run(2560, "predictor");  // exact to well below the errors compared
  double e[3], p[3];
  const int per_tc[3] = {40, 80, 160};
  for (int k = 0; k < 3; ++k) {
    e[k] = test::max_distance(box, run(per_tc[k], "half-step").first, ref);
    p[k] = test::max_distance(box, run(per_tc[k], "predictor").first, ref);
  }
  if (getenv("PARDEM_TEST_VERBOSE"))
    for (int k = 0; k < 3; ++k) printf("dt = tc/%d: half-step %.3e, predictor %.3e\n", per_tc[k], e[k], p[k]);
  EXPECT_NEAR(e[0] / e[1], 2.0, 0.25);
  EXPECT_NEAR(e[1] / e[2], 2.0, 0.25);
  EXPECT_NEAR(p[1] / p[2], 4.0, 0.6);
  EXPECT_GT(e[2], 5.0 * p[2]);  // at the same dt the predictor is far more accurate
}

// Total momentum stays at its initial value (zero) to round-off, with friction and all contact
// damping on (forces are equal and opposite pair by pair), on any rank count.
TEST(Integrator, MomentumIsConserved) {
  const std::string dir = test::scratch_dir("momentum");
  Comm comm;
  // Larger velocities: contacts open and close, particles cross rank boundaries.
  Simulation sim(comm, lattice_job(dir, "momentum", 0.005, 0.1, 100, 20, 0, 0, 0.05), test::quiet_options());
  const Vec3 L = sim.box().lengths();
  double scale = 0;
  for (int k = 0; k < 2000; ++k) {
    sim.step(L, false);
    if (k % 500 == 499) {
      Vec3 p = Vec3::Zero();
      double s = 0;
      for (const auto& st : sim.gather_state()) {
        p += 8377.58 * st.v;  // all masses equal (r = 1, rho = 2000)
        s += 8377.58 * st.v.norm();
      }
      scale = std::max(scale, s);
      EXPECT_LT(p.norm(), 1e-13 * scale) << "step " << k;
    }
  }
  EXPECT_GT(scale, 0.0);
}

// Without any damping and with mu = 0 the total energy is conserved up to the integrator's
// error, which shrinks as dt^2 (here with contacts opening and closing: overlap 0.01 and
// velocities of rms 0.02).
TEST(Integrator, EnergyErrorShrinksAtSecondOrder) {
  const std::string dir = test::scratch_dir("energy");
  auto drift = [&](double dt) {
    Comm comm;
    Simulation sim(comm, lattice_job(dir, "energy", dt, 0.0, 0, 0, 0, 0, 0.02), test::quiet_options());
    const Vec3 L = sim.box().lengths();
    sim.evaluate_forces(true);
    const auto g0 = sim.measure();
    const double e0 = g0.e_kin + g0.e_el_normal;
    double worst = 0;
    const int steps = static_cast<int>(std::lround(20.0 / dt));
    for (int k = 0; k < steps; ++k) {
      const bool rec = (k % 10 == 9);
      sim.step(L, rec);
      if (rec) {
        const auto g = sim.measure();
        worst = std::max(worst, std::abs(g.e_kin + g.e_el_normal - e0) / e0);
      }
    }
    return worst;
  };
  const double e1 = drift(0.02), e2 = drift(0.01), e3 = drift(0.005);
  if (getenv("PARDEM_TEST_VERBOSE")) printf("energy error: %.3e %.3e %.3e\n", e1, e2, e3);
  EXPECT_LT(e1, 1e-2);
  EXPECT_NEAR(e1 / e2, 4.0, 1.0);
  EXPECT_NEAR(e2 / e3, 4.0, 1.0);
}
