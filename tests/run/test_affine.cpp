// Affine deformation: a dilute gas at rest under the uniaxial strain path follows the box
// exactly (positions scale with the box lengths, nothing else moves), on any rank count.
#include <gtest/gtest.h>

#include "../support/scenes.hpp"

using namespace pardem;

TEST(Affine, GasAtRestFollowsTheBox) {
  const std::string dir = test::scratch_dir("affine");
  // 125 spheres on a loose grid with random offsets: no contacts.
  std::vector<io::ParticleRecord> p;
  Random rng(3);
  for (int k = 0; k < 125; ++k) {
    io::ParticleRecord r;
    r.id = static_cast<GlobalId>(k);
    r.radius = 0.8 + 0.4 * rng.uniform();
    r.x = Vec3((k % 5) * 8.0 + 2 + rng.uniform(), (k / 5 % 5) * 8.0 + 2 + rng.uniform(),
               (k / 25) * 8.0 + 2 + rng.uniform());
    p.push_back(r);
  }
  const char* body =
      "[contact]\nkn = 1e5\nkt = 2e4\ngamma_n = 100\ngamma_t = 20\nmu = 0.1\n"
      "[damping]\ntranslational = 100\nrotational = 20\n"
      "[time]\ndt_over_tc = 0.02\n[neighbors]\nskin = 0.1\n"
      "[[phase]]\nname = \"load\"\nkind = \"deform\"\ndirection = [0.0, 0.0, 1.0]\n"
      "strain_amplitude = 0.3\nperiod = 40.0\ntau_end = 0.5\n"
      "[[phase]]\nname = \"unload\"\nkind = \"deform\"\ndirection = [0.0, 0.0, 1.0]\n"
      "strain_amplitude = 0.3\nperiod = 40.0\ntau_begin = 0.5\ntau_end = 0.75\n";
  Comm comm;
  Simulation sim(comm, test::particle_job(dir, "affine", Vec3(40, 40, 40), p, body), test::quiet_options());
  const auto before = sim.gather_state();
  sim.run();
  const auto after = sim.gather_state();
  // tau = 0.75 on the cosine path: L_z = L0 (1 - 0.3 (1 - cos(1.5 pi)) / 2) = 0.85 L0.
  EXPECT_NEAR(sim.box().length(2), 40.0 * 0.85, 1e-12);
  EXPECT_EQ(sim.box().length(0), 40.0);
  ASSERT_EQ(before.size(), after.size());
  for (size_t k = 0; k < before.size(); ++k) {
    for (int a = 0; a < 3; ++a) EXPECT_EQ(before[k].pos.c[a], after[k].pos.c[a]);  // fractions unchanged
    EXPECT_EQ(after[k].v.norm(), 0.0);
    // x = s L(tau): the physical position scaled with the box along z only.
    const Vec3 x0 = Box(Vec3(40, 40, 40)).position(before[k].pos), x1 = sim.box().position(after[k].pos);
    EXPECT_NEAR(x1[2], x0[2] * 0.85, 1e-12);
    EXPECT_EQ(x1[0], x0[0]);
  }
  EXPECT_EQ(sim.measure().contacts, 0);
}
