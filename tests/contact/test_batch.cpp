// The contact law exists once (contact/linear_spring_dashpot.hpp) and runs on SIMD lanes through
// contact::run_batch. Checked here on random pairs (sticking, sliding, springs that need their
// length restored, zero springs, partial batches):
//  - a vector lane gives the bits of a scalar call of the same law (run_batch adds no arithmetic);
//  - the law agrees with an independent textbook formulation (tests/contact/reference_law.hpp)
//    to 1e-12;
//  - its physics: Coulomb's limit |f_t| <= mu max(f_n, 0), with equality on sliding contacts;
//    the spring in the tangent plane; the torques are the lever arms times n x f_t.
#include <gtest/gtest.h>

#include <cstring>

#include "pardem/contact/batch.hpp"
#include "pardem/contact/linear_spring_dashpot.hpp"
#include "pardem/core/random.hpp"
#include "reference_law.hpp"

using namespace pardem;
using namespace pardem::contact;

namespace {
Vec3 rvec(Random& r, double s) { return s * Vec3(r.uniform() - 0.5, r.uniform() - 0.5, r.uniform() - 0.5); }
Vec3 lane3(const double (&a)[3][kBatch], int l) { return Vec3(a[0][l], a[1][l], a[2][l]); }
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(L3 a, Vec3 b) { return same_bits(a.x, b.x()) && same_bits(a.y, b.y()) && same_bits(a.z, b.z()); }

struct Case {
  Vec3 d, vpi, vpj, wpi, wpj, vhi, vhj, whi, whj, xi;
  double ai, aj;
};

Case random_case(Random& rng, int kind) {
  Case k;
  k.ai = 0.8 + 0.4 * rng.uniform();
  k.aj = 0.8 + 0.4 * rng.uniform();
  k.d = rvec(rng, 1.0).normalized() * (k.ai + k.aj) * (1.0 - 0.05 * rng.uniform());
  k.vpi = rvec(rng, 0.02);
  k.vpj = rvec(rng, 0.02);
  k.vhi = rvec(rng, 0.02);
  k.vhj = rvec(rng, 0.02);
  k.wpi = rvec(rng, 0.02);
  k.wpj = rvec(rng, 0.02);
  k.whi = rvec(rng, 0.02);
  k.whj = rvec(rng, 0.02);
  // Springs: none, small (sticking), large (sliding), tilted out of the plane (rescaled).
  k.xi = kind == 0 ? Vec3::Zero() : rvec(rng, kind == 1 ? 1e-4 : (kind == 2 ? 0.1 : 1e-3));
  if (kind != 3) k.xi -= k.d.normalized() * k.d.normalized().dot(k.xi);
  return k;
}

void fill_lane(const Case& k, int l, BatchIn& in) {
  for (int a = 0; a < 3; ++a) {
    in.d[a][l] = k.d[a];
    in.dvp[a][l] = k.vpi[a] - k.vpj[a];
    in.dvh[a][l] = k.vhi[a] - k.vhj[a];
    in.wpi[a][l] = k.wpi[a];
    in.wpj[a][l] = k.wpj[a];
    in.whi[a][l] = k.whi[a];
    in.whj[a][l] = k.whj[a];
    in.xi[a][l] = k.xi[a];
  }
  in.r2[l] = k.d.squaredNorm();
  in.ai[l] = k.ai;
  in.aj[l] = k.aj;
}

template <bool F, bool D>
void compare(double mu) {
  const LawParams params{1e5, 2e4, D ? 100.0 : 0.0, D ? 20.0 : 0.0, mu};
  const double dt = 0.009;
  const LinearSpringDashpot<F, D> law(params, dt);
  Random rng(31);
  int sliding = 0, lanes_checked = 0;
  for (int batch = 0; batch < 20; ++batch) {
    BatchIn in;
    BatchOut out;
    Case c[kBatch];
    const int n = kBatch - batch % 5;  // also partial batches
    for (int l = 0; l < n; ++l) {
      c[l] = random_case(rng, l % 4);
      fill_lane(c[l], l, in);
    }
    BatchIn before = in;
    run_batch(law, n, in, out);
    for (int l = 0; l < n; ++l) {
      const Case& k = c[l];
      // 1. The lane's bits are those of a scalar call.
      const ContactOut o = law(load_lane<F>(before, l));
      EXPECT_TRUE(same_bits(o.f, lane3(out.f, l)) && same_bits(o.fn, out.fn[l]) && same_bits(o.delta, out.delta[l]) &&
                  o.sliding == (out.sliding[l] != 0));
      if (F) {
        EXPECT_TRUE(same_bits(o.xi, lane3(in.xi, l)) && same_bits(o.ti, lane3(out.ti, l)) &&
                    same_bits(o.tj, lane3(out.tj, l)));
      }
      // 2. The textbook formulation agrees.
      const reference::PairVelocities u{k.vpi, k.vpj, k.wpi, k.wpj, k.vhi, k.vhj, k.whi, k.whj};
      Vec3 xi = k.xi;
      reference::ContactForce ref;
      reference::reference_force<F, D>(params, dt, k.d, k.d.norm(), k.ai, k.aj, u, xi, ref);
      const double scale = ref.force.norm();
      EXPECT_NEAR((lane3(out.f, l) - ref.force).norm(), 0.0, 1e-12 * scale);
      EXPECT_NEAR(out.fn[l], ref.fn, 1e-12 * scale);
      EXPECT_EQ(out.sliding[l] != 0, ref.sliding);
      sliding += ref.sliding;
      ++lanes_checked;
      if (!F) continue;
      EXPECT_NEAR((lane3(out.ti, l) - ref.torque_i).norm(), 0.0, 1e-12 * scale);
      EXPECT_NEAR((lane3(out.tj, l) - ref.torque_j).norm(), 0.0, 1e-12 * scale);
      EXPECT_NEAR((lane3(in.xi, l) - xi).norm(), 0.0, 1e-12 * (xi.norm() + 1e-12));
      // 3. Physics: Coulomb, the tangent plane, the torques.
      const Vec3 n_l = lane3(out.n, l), ft = lane3(out.ft, l);
      const double limit = mu * std::max(out.fn[l], 0.0);
      EXPECT_LE(ft.norm(), limit * (1 + 1e-12));
      if (out.sliding[l]) {
        EXPECT_NEAR(ft.norm(), limit, 1e-12 * limit);
      }
      EXPECT_NEAR(n_l.dot(lane3(in.xi, l)), 0.0, 1e-12 * (lane3(in.xi, l).norm() + 1e-300));
      const double li = k.ai - 0.5 * out.delta[l];
      EXPECT_NEAR((lane3(out.ti, l) + li * n_l.cross(ft)).norm(), 0.0, 1e-12 * (ft.norm() * li + 1e-300));
    }
  }
  EXPECT_EQ(lanes_checked, 20 * kBatch - 4 * (0 + 1 + 2 + 3 + 4));
  if (F && mu > 0) {  // both regimes are exercised
    EXPECT_GT(sliding, 0);
    EXPECT_LT(sliding, lanes_checked);
  }
}
}  // namespace

TEST(ContactLaw, FrictionAndDamping) { compare<true, true>(0.1); }
TEST(ContactLaw, FrictionNoDamping) { compare<true, false>(0.1); }
TEST(ContactLaw, Frictionless) { compare<false, true>(0.0); }
TEST(ContactLaw, BareSprings) { compare<false, false>(0.0); }
