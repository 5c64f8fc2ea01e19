// "Skip what a scene does not need": each specialised kernel (no friction, no contact damping,
// no recording) gives the same trajectory as the general kernel with those terms set to zero.
// Doubles are compared with == (equal values; the sign of an exact zero may differ), fixed-point
// positions bit for bit.
#include <gtest/gtest.h>

#include "../support/scenes.hpp"

using namespace pardem;

namespace {

std::string job_text(const std::string& dir, double mu, double gn, double gt) {
  std::ostringstream s;
  s << "[job]\nname = \"variant\"\noutput = \"" << dir << "/out\"\n"
    << "[particles]\ncount = 600\nradius_mean = 1.0\npolydispersity = 1.5\ndensity = 2000.0\nseed = 5\n"
    << test::paper_law(mu, gn, gt) << "[damping]\ntranslational = 100\nrotational = 20\n"
    << "[time]\ndt_over_tc = 0.02\n[neighbors]\nskin = 0.1\n"
    << "[[phase]]\nname = \"gas\"\nkind = \"gas\"\nvolume_fraction = 0.3\nvelocity = 0.1\nduration = 2.0\n"
    << "[[phase]]\nname = \"compress\"\nkind = \"isotropic\"\nvolume_fraction = 0.65\nduration = 10.0\n"
    << "[[phase]]\nname = \"load\"\nkind = \"deform\"\nvolume_fraction_max = 0.72\nperiod = 20.0\ntau_end = 0.1\n";
  return s.str();
}

std::vector<ParticleState> run(const std::string& path, bool general, long every) {
  Comm comm;
  RunOptions o = test::quiet_options();
  o.force_general_kernel = general;
  Simulation sim(comm, pardem::load_job(path, {"output.every=" + std::to_string(every)}), o);
  sim.run();
  return sim.gather_state();
}

void expect_same(const std::vector<ParticleState>& a, const std::vector<ParticleState>& b) {
  ASSERT_EQ(a.size(), b.size());
  size_t differ = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    bool same = a[k].id == b[k].id && a[k].v == b[k].v && a[k].w == b[k].w && a[k].f == b[k].f;
    for (int c = 0; c < 3; ++c) same = same && a[k].pos.c[c] == b[k].pos.c[c];
    if (!same) ++differ;
  }
  EXPECT_EQ(differ, 0u);
}

void check(const std::string& tag, double mu, double gn, double gt) {
  const std::string dir = test::scratch_dir(tag);
  const std::string path = dir + "/variant.toml";
  test::write_file(path, job_text(dir, mu, gn, gt));
  const auto special = run(path, false, 1000);
  const auto general = run(path, true, 1000);
  expect_same(special, general);
}

}  // namespace

TEST(KernelVariants, FrictionlessEqualsGeneralWithMuZero) { check("var-mu0", 0.0, 100, 20); }
TEST(KernelVariants, UndampedEqualsGeneralWithGammaZero) { check("var-g0", 0.1, 0, 0); }
TEST(KernelVariants, BareSpringsEqualGeneralWithMuAndGammaZero) { check("var-bare", 0.0, 0, 0); }

// Recording contacts for the analysis on every step does not change the trajectory.
TEST(KernelVariants, AnalysisDoesNotPerturbTheTrajectory) {
  const std::string dir = test::scratch_dir("var-rec");
  const std::string path = dir + "/variant.toml";
  test::write_file(path, job_text(dir, 0.1, 100, 20));
  expect_same(run(path, false, 1), run(path, false, 100000));
}
