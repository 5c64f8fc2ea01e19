// The vectorised (batched) contact law used by the force loop agrees with the scalar reference
// law of contact/linear_spring_dashpot.hpp on random pairs: sticking, sliding, springs that need
// their length restored, and zero springs.
#include <gtest/gtest.h>

#include "pardem/contact/batch.hpp"
#include "pardem/core/random.hpp"

using namespace pardem;
using namespace pardem::contact;

namespace {
Vec3 rvec(Random& r, double s) { return s * Vec3(r.uniform() - 0.5, r.uniform() - 0.5, r.uniform() - 0.5); }

template <bool F, bool D>
void compare(double mu) {
  const LawParams law{1e5, 2e4, 100, 20, mu};
  const double dt = 0.009;
  Random rng(31);
  for (int batch = 0; batch < 20; ++batch) {
    BatchIn in;
    BatchOut out;
    struct Case { Vec3 d, vpi, vpj, wpi, wpj, vhi, vhj, whi, whj, xi; double ai, aj; } c[kBatch];
    const int n = kBatch - batch % 5;  // also partial batches
    for (int l = 0; l < n; ++l) {
      Case& k = c[l];
      k.ai = 0.8 + 0.4 * rng.uniform();
      k.aj = 0.8 + 0.4 * rng.uniform();
      k.d = rvec(rng, 1.0).normalized() * (k.ai + k.aj) * (1.0 - 0.05 * rng.uniform());
      k.vpi = rvec(rng, 0.02); k.vpj = rvec(rng, 0.02); k.vhi = rvec(rng, 0.02); k.vhj = rvec(rng, 0.02);
      k.wpi = rvec(rng, 0.02); k.wpj = rvec(rng, 0.02); k.whi = rvec(rng, 0.02); k.whj = rvec(rng, 0.02);
      // Springs: none, small (sticking), large (sliding), tilted out of the plane (rescaled).
      const int kind = l % 4;
      k.xi = kind == 0 ? Vec3::Zero() : rvec(rng, kind == 1 ? 1e-4 : (kind == 2 ? 0.1 : 1e-3));
      if (kind != 3) k.xi -= k.d.normalized() * k.d.normalized().dot(k.xi);
      for (int a = 0; a < 3; ++a) {
        in.d[a][l] = k.d[a];
        in.dvp[a][l] = k.vpi[a] - k.vpj[a];
        in.dvh[a][l] = k.vhi[a] - k.vhj[a];
        in.wpi[a][l] = k.wpi[a]; in.wpj[a][l] = k.wpj[a];
        in.whi[a][l] = k.whi[a]; in.whj[a][l] = k.whj[a];
        in.xi[a][l] = k.xi[a];
      }
      in.r2[l] = k.d.squaredNorm();
      in.ai[l] = k.ai;
      in.aj[l] = k.aj;
    }
    contact_batch<F, D>(law, dt, n, in, out);
    int sliding = 0;
    for (int l = 0; l < n; ++l) {
      Case& k = c[l];
      const PairVelocities u{k.vpi, k.vpj, k.wpi, k.wpj, k.vhi, k.vhj, k.whi, k.whj};
      Vec3 xi = k.xi;
      ContactForce ref;
      contact_force<F, D>(law, dt, k.d, k.d.norm(), k.ai, k.aj, u, xi, ref);
      const double scale = ref.force.norm();
      EXPECT_NEAR((Vec3(out.f[0][l], out.f[1][l], out.f[2][l]) - ref.force).norm(), 0.0, 1e-12 * scale);
      EXPECT_NEAR(out.fn[l], ref.fn, 1e-12 * scale);
      EXPECT_EQ(out.sliding[l] != 0, ref.sliding);
      sliding += ref.sliding;
      if (F) {
        EXPECT_NEAR((Vec3(out.ti[0][l], out.ti[1][l], out.ti[2][l]) - ref.torque_i).norm(), 0.0, 1e-12 * scale);
        EXPECT_NEAR((Vec3(out.tj[0][l], out.tj[1][l], out.tj[2][l]) - ref.torque_j).norm(), 0.0, 1e-12 * scale);
        EXPECT_NEAR((Vec3(in.xi[0][l], in.xi[1][l], in.xi[2][l]) - xi).norm(), 0.0, 1e-12 * (xi.norm() + 1e-12));
      }
    }
    if (F && mu > 0) {  // both regimes are exercised
      EXPECT_GT(sliding, 0);
      EXPECT_LT(sliding, n);
    }
  }
}
}  // namespace

TEST(BatchedLaw, MatchesScalarLawWithFrictionAndDamping) { compare<true, true>(0.1); }
TEST(BatchedLaw, MatchesScalarLawWithFrictionNoDamping) { compare<true, false>(0.1); }
TEST(BatchedLaw, MatchesScalarLawFrictionless) { compare<false, true>(0.0); }
TEST(BatchedLaw, MatchesScalarLawBareSprings) { compare<false, false>(0.0); }
