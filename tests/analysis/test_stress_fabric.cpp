// Stress, fabric and coordination of configurations with a known answer, on any rank count.
#include <gtest/gtest.h>

#include "../support/scenes.hpp"

using namespace pardem;

namespace {
const char* kStatic =
    "[time]\ndt = 0.001\n[neighbors]\nskin = 0.1\n"
    "[[phase]]\nname = \"run\"\nkind = \"relax\"\nduration = 1.0\n";
}

// A compressed simple cubic lattice of spacing d = 2r - delta at rest: every particle has six
// contacts of force kn delta and branch length d, so sigma = kn delta / d^2 on the diagonal, the
// fabric is v diag(2, 2, 2) with trace v C, C = 6 and there are no rattlers.
TEST(StressFabric, CompressedCubicLattice) {
  const std::string dir = test::scratch_dir("lattice");
  const int n = 6;
  const double r = 1.0, delta = 0.02, d = 2 * r - delta, kn = 1e5;
  Comm comm;
  Simulation sim(comm,
                 test::particle_job(dir, "lattice", Vec3(n * d, n * d, n * d), test::cubic_lattice(n, r, d),
                                    test::paper_law(0.1) + kStatic),
                 test::quiet_options());
  sim.evaluate_forces(true);
  const GlobalQuantities g = sim.measure();
  const double v = n * n * n * (4.0 / 3.0 * M_PI) / std::pow(n * d, 3);
  EXPECT_EQ(g.particles, n * n * n);
  EXPECT_EQ(g.contacts, 3 * n * n * n);
  EXPECT_EQ(g.rattlers, 0);
  EXPECT_DOUBLE_EQ(g.coordination, 6.0);
  EXPECT_NEAR(g.volume_fraction, v, 1e-14);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      EXPECT_NEAR(g.stress(a, b), a == b ? kn * delta / (d * d) : 0.0, 1e-9) << a << b;
      EXPECT_NEAR(g.fabric(a, b), a == b ? 2.0 * v : 0.0, 1e-13) << a << b;
    }
  EXPECT_NEAR(g.fabric.trace(), v * g.coordination, 1e-13);
  EXPECT_NEAR(g.pressure, kn * delta / (d * d), 1e-9);
  EXPECT_NEAR(g.s_dev, 0.0, 1e-12);
  EXPECT_NEAR(g.f_dev, 0.0, 1e-12);
  EXPECT_NEAR(g.e_el_normal, 3 * n * n * n * 0.5 * kn * delta * delta, 1e-9);
  EXPECT_NEAR(g.mean_fn, kn * delta, 1e-9);
  EXPECT_EQ(g.e_kin, 0.0);
}

// A uniaxially compressed lattice (spacing d_z < d_x = d_y): the stress and fabric are diagonal,
// sigma_zz = kn delta_z / (d_x d_y) and sigma_xx = kn delta_x / (d_y d_z); S_dev and its sign
// follow from the invariants.
TEST(StressFabric, AnisotropicLattice) {
  const std::string dir = test::scratch_dir("aniso");
  const int n = 6;
  const double dx = 1.99, dz = 1.97, kn = 1e5;
  auto p = test::cubic_lattice(n, 1.0, dx);
  for (auto& q : p) q.x[2] *= dz / dx;
  Comm comm;
  Simulation sim(comm,
                 test::particle_job(dir, "aniso", Vec3(n * dx, n * dx, n * dz), p, test::paper_law(0.1) + kStatic),
                 test::quiet_options());
  sim.evaluate_forces(true);
  const GlobalQuantities g = sim.measure();
  const double sxx = kn * (2 - dx) / (dx * dz), szz = kn * (2 - dz) / (dx * dx);
  EXPECT_NEAR(g.stress(0, 0), sxx, 1e-8);
  EXPECT_NEAR(g.stress(1, 1), sxx, 1e-8);
  EXPECT_NEAR(g.stress(2, 2), szz, 1e-8);
  const double p0 = (2 * sxx + szz) / 3;
  EXPECT_NEAR(g.pressure, p0, 1e-8);
  EXPECT_NEAR(g.s_dev, std::abs(szz - sxx) / p0, 1e-12);  // sqrt(3 J2) = |s_zz - s_xx| here
  EXPECT_GT(g.s_dev_signed, 0.0);                         // the axial stress is the larger
  EXPECT_NEAR(g.f_dev, 0.0, 1e-12);                       // six contacts each, isotropic fabric
}
