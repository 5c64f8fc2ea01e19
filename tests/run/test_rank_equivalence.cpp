// Rank-count equivalence: the same job on one rank (MPI_COMM_SELF of rank 0) and on all ranks of
// this test gives bitwise identical particle states and global quantities, through a gas phase
// (fast particles migrating), isotropic compression and uniaxial loading with friction.
#include <gtest/gtest.h>

#include <cstring>

#include "../support/scenes.hpp"

using namespace pardem;

namespace {

std::string job_text(const std::string& dir, double mu) {
  std::ostringstream s;
  s << "[job]\nname = \"equiv\"\noutput = \"" << dir << "/out\"\n"
    << "[particles]\ncount = 800\nradius_mean = 1.0\npolydispersity = 1.5\ndensity = 2000.0\nseed = 11\n"
    << test::paper_law(mu) << "[damping]\ntranslational = 100\nrotational = 20\n"
    << "[time]\ndt_over_tc = 0.02\n[neighbors]\nskin = 0.1\n"
    << "[[phase]]\nname = \"gas\"\nkind = \"gas\"\nvolume_fraction = 0.3\nvelocity = 0.1\nduration = 3.0\n"
    << "[[phase]]\nname = \"compress\"\nkind = \"isotropic\"\nvolume_fraction = 0.64\nduration = 15.0\n"
    << "[[phase]]\nname = \"load\"\nkind = \"deform\"\nvolume_fraction_max = 0.75\nperiod = 40.0\ntau_end = 0.1\n";
  return s.str();
}

struct Result {
  std::vector<ParticleState> state;
  GlobalQuantities g;
  std::int64_t steps = 0, rebuilds = 0;
};

Result run(MPI_Comm c, const std::string& path) {
  Comm comm(c);
  Simulation sim(comm, pardem::load_job(path), test::quiet_options());
  sim.run();
  // One more recorded step, so measure() has this state's contacts.
  sim.step(sim.box().lengths(), true);
  return {sim.gather_state(), sim.measure(), sim.step_count(), sim.rebuilds()};
}

void expect_bitwise_equal(const Result& a, const Result& b) {
  ASSERT_EQ(a.state.size(), b.state.size());
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.rebuilds, b.rebuilds);
  size_t differ = 0;
  for (size_t k = 0; k < a.state.size(); ++k)
    if (std::memcmp(&a.state[k], &b.state[k], sizeof(ParticleState)) != 0) ++differ;
  EXPECT_EQ(differ, 0u) << "particles whose state differs";
  EXPECT_EQ(0, std::memcmp(a.g.stress.data(), b.g.stress.data(), sizeof(Mat3)));
  EXPECT_EQ(0, std::memcmp(a.g.fabric.data(), b.g.fabric.data(), sizeof(Mat3)));
  EXPECT_EQ(a.g.contacts, b.g.contacts);
  EXPECT_EQ(a.g.e_kin, b.g.e_kin);
  EXPECT_EQ(a.g.e_el_tangential, b.g.e_el_tangential);
  EXPECT_EQ(a.g.frac_wst, b.g.frac_wst);
  EXPECT_EQ(a.g.frac_ssl, b.g.frac_ssl);
}

void check(double mu, const std::string& tag) {
  const std::string dir = test::scratch_dir(tag);
  const std::string path = dir + "/equiv.toml";
  test::write_file(path, job_text(dir, mu));
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  Result reference;
  if (rank == 0) reference = run(MPI_COMM_SELF, path);
  const Result parallel = run(MPI_COMM_WORLD, path);
  if (rank == 0) {
    EXPECT_GT(reference.g.contacts, 1000);  // a dense, loaded packing
    EXPECT_GT(reference.steps, 2000);
    expect_bitwise_equal(reference, parallel);
  }
}

}  // namespace

TEST(RankEquivalence, FrictionalPackingIsBitwiseIdentical) { check(0.1, "equiv-mu01"); }
TEST(RankEquivalence, FrictionlessPackingIsBitwiseIdentical) { check(0.0, "equiv-mu0"); }
