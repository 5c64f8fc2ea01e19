// Numerical stability under stress: the dt bound, blow-up detection with a diagnosis, large
// overlaps, non-finite values, long undamped runs, wide polydispersity, stiff and soft
// tangential springs, particles faster than the skin allows.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>

#include "../support/scenes.hpp"

using namespace pardem;

namespace {

constexpr double kMass1 = 2000.0 * 4.0 / 3.0 * M_PI;  // r = 1

std::string lattice_body(const std::string& time, double mu, double gamma, const std::string& extra = "") {
  std::ostringstream s;
  s << test::paper_law(mu, gamma, gamma / 5) << "[damping]\ntranslational = " << gamma << "\nrotational = " << gamma / 5
    << "\n[time]\n"
    << time << "\n[neighbors]\nskin = 0.1\n"
    << extra << "[[phase]]\nname = \"run\"\nkind = \"relax\"\nduration = 1000.0\n";
  return s.str();
}

io::Job lattice(const std::string& dir, const std::string& name, const std::string& body, double speed = 0.02) {
  const double d = 1.99;
  return test::particle_job(dir, name, Vec3(4 * d, 4 * d, 4 * d), test::cubic_lattice(4, 1.0, d, speed), body);
}

// The bound the start-up check uses for this law (2 / (sqrt(12) omega0) of the lightest pair).
double bound(double mu) {
  const contact::LawParams law = contact::linear_law(1e5, 2e4, 100, 20, mu);
  const auto n = contact::normal_timing(law, kMass1, kMass1), t = contact::tangential_timing(law, kMass1, kMass1);
  return 2.0 / (std::sqrt(12.0) * std::max(n.omega0, mu > 0 ? t.omega0 : 0.0));
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Stability, StableBelowTheBoundRefusedAboveDetectedWhenForced) {
  const std::string dir = test::scratch_dir("dtbound");
  const double b = bound(0.1);
  {  // 0.95 of the bound: a dense frictional lattice with every dissipation runs and stays bounded
    Comm comm;
    Simulation sim(comm, lattice(dir, "below", lattice_body("dt = " + std::to_string(0.95 * b), 0.1, 100)),
                   test::quiet_options());
    for (int k = 0; k < 3000; ++k) sim.step(sim.box().lengths(), k == 2999);
    EXPECT_TRUE(std::isfinite(sim.measure().e_kin));
    EXPECT_LT(sim.measure().max_overlap_ratio, 0.05);
  }
  // 1.05 of it: refused at start-up, naming the key, dt/tc_min and the bound.
  const std::string refused = message_of([&] {
    Comm comm;
    Simulation sim(comm, lattice(dir, "above", lattice_body("dt = " + std::to_string(1.05 * b), 0.1, 100)),
                   test::quiet_options());
  });
  EXPECT_NE(refused.find("time.dt: dt = "), std::string::npos) << refused;
  EXPECT_NE(refused.find("is above the stability bound"), std::string::npos) << refused;
  // Forced to 4x the bound (past the lattice's own limit): the growth is caught and diagnosed,
  // and the state is kept in an emergency checkpoint.
  const std::string out = dir + "/forced-out";
  const std::string blown = message_of([&] {
    Comm comm;
    RunOptions o = test::quiet_options();
    o.write_files = true;
    o.output_dir = out;
    Simulation sim(
        comm,
        lattice(dir, "forced",
                lattice_body("dt = " + std::to_string(4.0 * b), 0.1, 100, "[safety]\nallow_unstable_dt = true\n")),
        o);
    sim.run();
  });
  EXPECT_NE(blown.find("numerical blow-up"), std::string::npos) << blown;
  EXPECT_NE(blown.find("particle"), std::string::npos) << blown;
  EXPECT_NE(blown.find("tc_min"), std::string::npos) << blown;
  EXPECT_NE(blown.find("checkpoint-emergency.h5"), std::string::npos) << blown;
  EXPECT_TRUE(std::filesystem::exists(out + "/checkpoint-emergency.h5"));
}

// Overlaps beyond the stated fraction of the smaller radius (safety.max_overlap, default 0.6; the
// paper's compression to v = 0.82 reaches about 0.5) stop the run with the particles named: a bad
// insertion at the default limit, and an extreme compression (towards v = 0.94) at a stated 0.3.
TEST(Stability, LargeOverlapsAreDetected) {
  const std::string dir = test::scratch_dir("squeeze");
  {
    std::ostringstream body;
    body << test::paper_law(0.1) << "[time]\ndt_over_tc = 0.02\n[neighbors]\nskin = 0.1\n"
         << "[[phase]]\nname = \"run\"\nkind = \"relax\"\nduration = 10.0\n";
    const std::string m = message_of([&] {
      Comm comm;
      Simulation sim(comm,
                     test::particle_job(dir, "insert", Vec3(20, 20, 20),
                                        test::pair_of(1.0, 0.8, Vec3(10, 10, 10), Vec3(1.8 - 0.56, 0, 0)), body.str()),
                     test::quiet_options());
      sim.run();
    });
    EXPECT_NE(m.find("particles 0 and 1 overlap by 0.56 = 0.7 of the smaller radius (limit safety.max_overlap = 0.6)"),
              std::string::npos)
        << "message: " << m;
  }
  std::ostringstream s;
  s << "[job]\nname = \"squeeze\"\noutput = \"" << dir << "/out\"\n"
    << "[particles]\ncount = 400\nradius_mean = 1.0\npolydispersity = 1.5\ndensity = 2000.0\nseed = 4\n"
    << test::paper_law(0.1) << "[damping]\ntranslational = 100\nrotational = 20\n"
    << "[time]\ndt_over_tc = 0.02\n[neighbors]\nskin = 0.1\n[safety]\nmax_overlap = 0.3\n"
    << "[[phase]]\nname = \"gas\"\nkind = \"gas\"\nvolume_fraction = 0.3\nduration = 1.0\n"
    << "[[phase]]\nname = \"squeeze\"\nkind = \"isotropic\"\nvolume_fraction = 0.94\nduration = 40.0\n";
  test::write_file(dir + "/squeeze.toml", s.str());
  double reached = 0;
  const std::string m = message_of([&] {
    Comm comm;
    Simulation sim(comm, pardem::load_job(dir + "/squeeze.toml"), test::quiet_options());
    try {
      sim.run();
    } catch (...) {
      reached = sim.box().volume();
      throw;
    }
  });
  EXPECT_NE(m.find("overlap too large"), std::string::npos) << "message: " << m;
  EXPECT_NE(m.find("of the smaller radius (limit safety.max_overlap = 0.3)"), std::string::npos) << m;
  EXPECT_GT(reached, 0.0);  // stopped on the way, not at the end
}

TEST(Stability, NonFiniteValuesStopWithinOneStep) {
  const std::string dir = test::scratch_dir("nan");
  for (const char* what : {"velocity", "force"}) {
    setenv("PARDEM_TEST_INJECT", (std::string("40:") + what).c_str(), 1);
    Comm comm;
    Simulation sim(comm, lattice(dir, "nan", lattice_body("dt_over_tc = 0.02", 0.1, 100)), test::quiet_options());
    const std::string m = message_of([&] {
      for (int k = 0; k < 100; ++k) sim.step(sim.box().lengths(), false);
    });
    unsetenv("PARDEM_TEST_INJECT");
    EXPECT_NE(m.find("non-finite state after step 40"), std::string::npos) << what << ": message: " << m;
    EXPECT_NE(m.find("particle 0"), std::string::npos) << m;
    EXPECT_EQ(sim.step_count(), 40) << what;  // it stopped in the very next step
  }
}

// 400 time units (~600 contact durations) without any damping and mu = 0, in a compressed FCC
// lattice (12 closed contacts each, no floppy modes): the energy error stays bounded - its
// largest value over 400 time units is that of the first 40 - and falls as dt^2.
TEST(Stability, LongUndampedRunHasBoundedEnergyError) {
  const std::string dir = test::scratch_dir("long");
  const double d = 1.99, c = d * std::sqrt(2.0);
  auto worst_error = [&](double dt, double t_end) {
    std::ostringstream s;
    s << test::paper_law(0.0, 0, 0) << "[time]\ndt = " << dt << "\n[neighbors]\nskin = 0.1\n"
      << "[[phase]]\nname = \"run\"\nkind = \"relax\"\nduration = 400.0\n";
    Comm comm;
    Simulation sim(
        comm, test::particle_job(dir, "long", Vec3(3 * c, 3 * c, 3 * c), test::fcc_lattice(3, 1.0, d, 0.02), s.str()),
        test::quiet_options());
    sim.evaluate_forces(true);
    const auto g0 = sim.measure();
    const double e0 = g0.e_kin + g0.e_el_normal;
    double worst = 0;
    const int steps = static_cast<int>(std::lround(t_end / dt));
    for (int k = 0; k < steps; ++k) {
      const bool rec = k % 10 == 9;
      sim.step(sim.box().lengths(), rec);
      if (rec) {
        const auto g = sim.measure();
        worst = std::max(worst, std::abs(g.e_kin + g.e_el_normal - e0) / e0);
      }
    }
    return worst;
  };
  const double long1 = worst_error(0.01, 400.0), short1 = worst_error(0.01, 40.0);
  const double long2 = worst_error(0.005, 400.0);
  if (getenv("PARDEM_TEST_VERBOSE")) printf("worst %.3e (40 t.u. %.3e), dt/2: %.3e\n", long1, short1, long2);
  EXPECT_LT(long1, 1e-3);
  EXPECT_LT(long1, 1.05 * short1);       // no drift: 400 time units are no worse than the first 40
  EXPECT_NEAR(long1 / long2, 4.0, 0.2);  // second order
}

// A widely polydisperse packing (w = 3, radii 0.5 to 1.5) prepares and loads without trouble,
// and stays bitwise rank-count independent.
TEST(Stability, WidePolydispersity) {
  const std::string dir = test::scratch_dir("wide");
  std::ostringstream s;
  s << "[job]\nname = \"wide\"\noutput = \"" << dir << "/out\"\n"
    << "[particles]\ncount = 600\nradius_mean = 1.0\npolydispersity = 3.0\ndensity = 2000.0\nseed = 8\n"
    << test::paper_law(0.1) << "[damping]\ntranslational = 100\nrotational = 20\n"
    << "[time]\ndt_over_tc = 0.02\n[neighbors]\nskin = 0.1\n"
    << "[[phase]]\nname = \"gas\"\nkind = \"gas\"\nvolume_fraction = 0.3\nvelocity = 0.1\nduration = 2.0\n"
    << "[[phase]]\nname = \"compress\"\nkind = \"isotropic\"\nvolume_fraction = 0.68\nduration = 15.0\n"
    << "[[phase]]\nname = \"load\"\nkind = \"deform\"\nvolume_fraction_max = 0.74\nperiod = 40.0\ntau_end = 0.1\n";
  test::write_file(dir + "/wide.toml", s.str());
  auto run = [&](MPI_Comm c) {
    Comm comm(c);
    Simulation sim(comm, pardem::load_job(dir + "/wide.toml"), test::quiet_options());
    sim.run();
    sim.step(sim.box().lengths(), true);
    return std::make_pair(sim.gather_state(), sim.measure());
  };
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  std::pair<std::vector<ParticleState>, GlobalQuantities> ref;
  if (rank == 0) ref = run(MPI_COMM_SELF);
  const auto all = run(MPI_COMM_WORLD);
  if (rank != 0) return;
  EXPECT_GT(all.second.pressure, 0.0);
  EXPECT_GT(all.second.coordination, 4.0);
  EXPECT_LT(all.second.max_overlap_ratio, 0.35);  // of the smallest radii, 0.5
  ASSERT_EQ(ref.first.size(), all.first.size());
  size_t differ = 0;
  for (size_t k = 0; k < ref.first.size(); ++k)
    differ += std::memcmp(&ref.first[k], &all.first[k], sizeof(ParticleState)) != 0;
  EXPECT_EQ(differ, 0u);
}

// Stiff (kt = kn) and soft (kt = kn/100) tangential springs: the sticking limit of an oblique
// impact follows -cos(pi sqrt(3.5 kt/kn)) (several tangential oscillations per contact for the
// stiff one), and the dt bound accounts for the stiffer tangential frequency.
TEST(Stability, StiffAndSoftTangentialSprings) {
  const std::string dir = test::scratch_dir("ktkn");
  for (double ratio : {1.0, 0.01}) {
    const double kt = 1e5 * ratio, tc = contact::normal_timing(contact::linear_law(1e5, kt, 0, 0, 10), kMass1, kMass1).tc;
    std::ostringstream body;
    body << "[contact]\nkn = 1e5\nkt = " << kt << "\nmu = 10.0\n[time]\ndt = " << tc / 4000
         << "\n[neighbors]\nskin = 0.05\n[[phase]]\nname = \"run\"\nkind = \"relax\"\nduration = 100.0\n";
    Comm comm;
    const double vn = 1e-3, vt = 1e-4;
    Simulation sim(comm,
                   test::particle_job(dir, "ktkn", Vec3(20, 20, 20),
                                      test::pair_of(1, 1, Vec3(10, 10, 10), Vec3(2.0 + 1e-6, 0, 0),
                                                    Vec3(-vn / 2, vt / 2, 0), Vec3(vn / 2, -vt / 2, 0)),
                                      body.str()),
                   test::quiet_options());
    // Run through the collision: until the pair has separated again.
    bool touched = false;
    for (int k = 0; k < 20000; ++k) {
      sim.step(sim.box().lengths(), false);
      const auto p0 = test::state_of(sim, 0), p1 = test::state_of(sim, 1);
      const double gap = sim.box().separation(p0.pos, p1.pos).norm() - 2.0;
      if (gap < 0) touched = true;
      if (touched && gap > 0) {
        const Vec3 vct = (p0.v - p1.v) + Vec3(1, 0, 0).cross(p0.w + p1.w);
        EXPECT_NEAR(-vct[1] / vt, -std::cos(M_PI * std::sqrt(3.5 * ratio)), 3e-3) << "kt/kn = " << ratio;
        break;
      }
    }
    EXPECT_TRUE(touched);
    // The bound: with kt = kn the tangential frequency sqrt(3.5) times the normal one sets it.
    const auto n = contact::normal_timing(contact::linear_law(1e5, kt, 0, 0, 10), kMass1, kMass1);
    const auto t = contact::tangential_timing(contact::linear_law(1e5, kt, 0, 0, 10), kMass1, kMass1);
    EXPECT_NEAR(sim.derived().dt_bound, 2.0 / (std::sqrt(12.0) * std::max(n.omega0, t.omega0)), 1e-12);
  }
}

TEST(Stability, ParticleFasterThanTheSkinAllowsIsDetected) {
  const std::string dir = test::scratch_dir("fast");
  std::ostringstream body;
  body << test::paper_law(0.1) << "[time]\ndt_over_tc = 0.02\n[neighbors]\nskin = 0.1\n"
       << "[[phase]]\nname = \"run\"\nkind = \"relax\"\nduration = 10.0\n";
  Comm comm;
  // 0.1 / 0.0092 = 10.9 is the largest speed the skin allows per step; this one goes 30.
  Simulation sim(comm,
                 test::particle_job(dir, "fast", Vec3(20, 20, 20),
                                    test::pair_of(1, 1, Vec3(10, 10, 10), Vec3(5, 0, 0), Vec3(30, 0, 0)), body.str()),
                 test::quiet_options());
  const std::string m = message_of([&] {
    sim.step(sim.box().lengths(), false);
    sim.step(sim.box().lengths(), false);
  });
  EXPECT_NE(m.find("particle 0 moved"), std::string::npos) << m;
  EXPECT_NE(m.find("more than the neighbor skin"), std::string::npos) << m;
}
