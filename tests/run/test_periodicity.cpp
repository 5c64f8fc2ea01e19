// Periodic boundaries: a contact across each face, edge and corner of the box gives the same
// force on any rank count; a contact that crosses the periodic face and rank boundaries keeps its
// tangential history (compared bit for bit with the same contact in the middle of the box).
#include <gtest/gtest.h>

#include <cstring>

#include "../support/scenes.hpp"

using namespace pardem;

namespace {
const char* kStatic =
    "[time]\ndt = 0.001\n[neighbors]\nskin = 0.1\n"
    "[[phase]]\nname = \"run\"\nkind = \"relax\"\nduration = 1.0\n";
}

TEST(Periodicity, ContactAcrossEveryFaceEdgeAndCorner) {
  const std::string dir = test::scratch_dir("faces");
  const double L = 20.0, a0 = 0.9, a1 = 1.1, delta = 0.013, kn = 1e5;
  int cases = 0;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        const Vec3 dir3 = Vec3(dx, dy, dz).normalized();
        // Midpoint on the boundary (face, edge or corner) along the directions that are non-zero.
        const Vec3 mid(dx ? 0.0 : L / 2, dy ? 0.0 : L / 2, dz ? 0.0 : L / 2);
        auto p = test::pair_of(a0, a1, mid, dir3 * (a0 + a1 - delta));
        for (auto& q : p)
          for (int a = 0; a < 3; ++a) q.x[a] = std::fmod(q.x[a] + L, L);
        Comm comm;
        Simulation sim(comm, test::particle_job(dir, "face", Vec3(L, L, L), p, test::paper_law(0.1) + kStatic),
                       test::quiet_options());
        sim.evaluate_forces(true);
        const ParticleState s0 = test::state_of(sim, 0), s1 = test::state_of(sim, 1);
        const Vec3 expect = kn * delta * dir3;  // on particle 0, which sits on the +dir side
        EXPECT_NEAR((s0.f - expect).norm(), 0.0, 1e-9) << "direction " << dx << dy << dz;
        EXPECT_NEAR((s1.f + expect).norm(), 0.0, 1e-9) << "direction " << dx << dy << dz;
        EXPECT_EQ(sim.measure().contacts, 1);
        ++cases;
      }
  EXPECT_EQ(cases, 26);
}

namespace {
// A periodic chain of 8 spheres along y, each overlapping its neighbors (so every contact stays
// closed), moving with velocity 0.5 along x, neighbors sliding past each other along z so that
// the tangential springs load. All coordinates are dyadic: x / L converts exactly to fixed point.
std::vector<ParticleState> run_chain(const std::string& dir, const std::string& name, double x0,
                                     const std::string& grid) {
  const double d = 2.0 - 1.0 / 64.0;
  std::vector<io::ParticleRecord> p;
  for (int k = 0; k < 8; ++k) {
    io::ParticleRecord r;
    r.id = static_cast<GlobalId>(k);
    r.radius = 1.0;
    r.x = Vec3(x0, (k + 0.5) * d, 8.0);
    r.v = Vec3(0.5, 0.0, (k % 2 ? 0.01 : -0.01));
    p.push_back(r);
  }
  std::ostringstream body;
  body << test::paper_law(0.5, 0, 0) << "[time]\ndt = 0.004\n[neighbors]\nskin = 0.1\n"
       << "[decomposition]\ngrid = " << grid << "\n"
       << "[[phase]]\nname = \"run\"\nkind = \"relax\"\nduration = 10.0\n";
  Comm comm;
  Simulation sim(comm, test::particle_job(dir, name, Vec3(16.0, 8 * d, 16.0), p, body.str()), test::quiet_options());
  for (int k = 0; k < 1000; ++k) sim.step(sim.box().lengths(), false);  // t = 4: x0 -> x0 + 2
  return sim.gather_state();
}
}  // namespace

TEST(Periodicity, ContactHistorySurvivesPeriodicAndRankCrossing) {
  const std::string dir = test::scratch_dir("chain");
  Comm comm;
  // Ranks cut x at 0 and 8 (and y at 0 and L/2 on 4 ranks), so the chain starting at x = 15.5
  // crosses the periodic face, which is also a rank boundary, while the one at 11.5 crosses nothing.
  const std::string grid = comm.size() == 1 ? "[1, 1, 1]" : (comm.size() == 2 ? "[2, 1, 1]" : "[2, 2, 1]");
  const auto crossing = run_chain(dir, "cross", 15.5, grid);
  const auto inside = run_chain(dir, "inside", 11.5, grid);
  ASSERT_EQ(crossing.size(), 8u);
  ASSERT_EQ(inside.size(), 8u);
  double ft = 0;
  for (size_t k = 0; k < 8; ++k) {
    // Same dynamics, positions offset by exactly L/4 along x (2^62 in fixed point).
    EXPECT_EQ(crossing[k].pos.c[0] - inside[k].pos.c[0], std::uint64_t(1) << 62);
    EXPECT_EQ(crossing[k].pos.c[1], inside[k].pos.c[1]);
    EXPECT_EQ(crossing[k].pos.c[2], inside[k].pos.c[2]);
    EXPECT_EQ(0, std::memcmp(&crossing[k].v, &inside[k].v, sizeof(Vec3)));
    EXPECT_EQ(0, std::memcmp(&crossing[k].w, &inside[k].w, sizeof(Vec3)));
    EXPECT_EQ(0, std::memcmp(&crossing[k].f, &inside[k].f, sizeof(Vec3)));
    EXPECT_EQ(0, std::memcmp(&crossing[k].t, &inside[k].t, sizeof(Vec3)));
    ft = std::max(ft, std::abs(crossing[k].f[2]));
    // The crossing chain really crossed: it started at 15.5 and is now near x = 1.5.
    EXPECT_LT(fixed_to_frac(crossing[k].pos.c[0]) * 16.0, 2.0);
  }
  EXPECT_GT(ft, 1.0);  // the tangential springs carry load (the test is not vacuous)
}
