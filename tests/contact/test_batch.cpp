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
#include "pardem/contact/hertz_mindlin.hpp"
#include "pardem/contact/linear_spring_dashpot.hpp"
#include "pardem/contact/rolling_torsion.hpp"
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
  const LawParams params = linear_law(1e5, 2e4, D ? 100.0 : 0.0, D ? 20.0 : 0.0, mu);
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

// Hertz-Mindlin (contact/hertz_mindlin.hpp): a lane gives the bits of a scalar call, and the forces
// are the closed forms of its header, written out here independently: f_n = (4/3) E* sqrt(R*)
// delta^(3/2) - gamma_n v_n with gamma_n = -2 sqrt(5/6) beta sqrt(2 E* sqrt(R* delta) m*), and on a
// sticking contact f_t = -8 G* sqrt(R* delta) xi' - gamma_t v_t (xi' the returned spring); Coulomb.
template <bool F, bool D>
void compare_hertz(double mu) {
  LawParams params;
  params.model = Model::HertzMindlin;
  params.mu = mu;
  params.hertz = {1.0e7, 0.3, D ? 0.5 : 1.0, 2000.0};
  const double dt = 0.002;
  const HertzMindlin<F, D> law(params, dt);
  const double E = 1.0e7 / (2 * (1 - 0.09)), G = 1.0e7 / 2.6 / (2 * 1.7);
  const double beta = std::log(D ? 0.5 : 1.0) / std::sqrt(std::pow(std::log(D ? 0.5 : 1.0), 2) + M_PI * M_PI);
  Random rng(37);
  int sliding = 0, lanes = 0;
  for (int batch = 0; batch < 20; ++batch) {
    BatchIn in;
    BatchOut out;
    Case c[kBatch];
    const int n = kBatch - batch % 5;
    for (int l = 0; l < n; ++l) {
      c[l] = random_case(rng, l % 4);
      fill_lane(c[l], l, in);
    }
    BatchIn before = in;
    run_batch(law, n, in, out);
    for (int l = 0; l < n; ++l, ++lanes) {
      const Case& k = c[l];
      const ContactOut o = law(load_lane<F>(before, l));
      EXPECT_TRUE(same_bits(o.f, lane3(out.f, l)) && same_bits(o.fn, out.fn[l]) && same_bits(o.delta, out.delta[l]) &&
                  o.sliding == (out.sliding[l] != 0));
      if (F) {
        EXPECT_TRUE(same_bits(o.xi, lane3(in.xi, l)) && same_bits(o.ti, lane3(out.ti, l)) &&
                    same_bits(o.tj, lane3(out.tj, l)));
      }
      const double r = k.d.norm(), delta = k.ai + k.aj - r, R = k.ai * k.aj / (k.ai + k.aj);
      const Vec3 nv = k.d / r;
      const double mi = 2000.0 * 4.0 / 3.0 * M_PI * std::pow(k.ai, 3), mj = 2000.0 * 4.0 / 3.0 * M_PI * std::pow(k.aj, 3);
      const double m = mi * mj / (mi + mj), damp = -2.0 * std::sqrt(5.0 / 6.0) * beta;
      const double vn = (k.vpi - k.vpj).dot(nv);
      const double fn = 4.0 / 3.0 * E * std::sqrt(R) * std::pow(delta, 1.5) -
                        (D ? damp * std::sqrt(2.0 * E * std::sqrt(R * delta) * m) * vn : 0.0);
      EXPECT_NEAR(out.fn[l], fn, 1e-12 * std::fabs(fn));
      if (!F) continue;
      const Vec3 ft = lane3(out.ft, l), xi = lane3(in.xi, l);
      const double li = k.ai - 0.5 * delta, lj = k.aj - 0.5 * delta;
      const Vec3 vc = (k.vpi - k.vpj) + nv.cross(li * k.wpi + lj * k.wpj), vt = vc - nv * nv.dot(vc);
      const double St = 8.0 * G * std::sqrt(R * delta);
      const Vec3 ft_spring = -St * xi - (D ? damp * std::sqrt(St * m) : 0.0) * vt;
      EXPECT_NEAR((ft - ft_spring).norm(), 0.0, 1e-11 * (ft.norm() + 1e-300)) << "lane " << l;
      const double limit = mu * std::max(out.fn[l], 0.0);
      EXPECT_LE(ft.norm(), limit * (1 + 1e-12));
      if (out.sliding[l]) {
        EXPECT_NEAR(ft.norm(), limit, 1e-12 * limit);
      }
      sliding += out.sliding[l] != 0;
      EXPECT_NEAR((lane3(out.ti, l) + li * nv.cross(ft)).norm(), 0.0, 1e-12 * (ft.norm() * li + 1e-300));
    }
  }
  if (F) {
    EXPECT_GT(sliding, 0);
    EXPECT_LT(sliding, lanes);
  }
}

// Rolling and torsion resistance (contact/rolling_torsion.hpp) on either law: a lane gives the bits
// of the scalar composition (the law, then its roll stage); each added torque is a couple (the
// torque on j is the opposite) made of R* n x f_r and R* f_o n with |f_r| <= mu_r f_n, |f_o| <=
// mu_o f_n; the rolling spring stays in the tangent plane.
template <class Law>
void compare_rolling(const LawParams& params) {
  const double dt = 0.004;
  const Law law(params, dt);
  Random rng(41);
  int limited = 0, lanes = 0;
  for (int batch = 0; batch < 20; ++batch) {
    BatchIn in;
    BatchOut out;
    Case c[kBatch];
    const int n = kBatch - batch % 5;
    for (int l = 0; l < n; ++l) {
      c[l] = random_case(rng, l % 4);
      c[l].whi = rvec(rng, 2.0);  // fast rotations: some springs reach their limits
      c[l].wpi = c[l].whi;
      fill_lane(c[l], l, in);
      const Vec3 xr = l % 3 == 0 ? Vec3::Zero() : rvec(rng, 1e-3);
      for (int a = 0; a < 3; ++a) in.xr[a][l] = xr[a];
      in.xo[l] = l % 3 == 0 ? 0.0 : 1e-3 * (rng.uniform() - 0.5);
    }
    BatchIn before = in;
    run_batch(law, n, in, out);
    for (int l = 0; l < n; ++l, ++lanes) {
      const ContactIn ci = load_lane<true>(before, l);
      const ContactOut o = law(ci);
      NormalPart q;
      q.n = o.n;
      q.delta = o.delta;
      q.fn = o.fn;
      const RollPart r = law.roll(ci, q, load_roll(before, l));
      EXPECT_TRUE(same_bits(r.springs.xr, lane3(in.xr, l)) && same_bits(r.springs.xo, in.xo[l]));
      EXPECT_TRUE(same_bits(o.ti + r.t, lane3(out.ti, l)) && same_bits(o.tj - r.t, lane3(out.tj, l)));
      const Vec3 n_l = lane3(out.n, l), t(r.t.x, r.t.y, r.t.z);
      const double R = c[l].ai * c[l].aj / (c[l].ai + c[l].aj), fn = std::max(out.fn[l], 0.0);
      const double t_o = t.dot(n_l), t_r = (t - t_o * n_l).norm();
      EXPECT_LE(t_r, params.rolling.mu_r * R * fn * (1 + 1e-12) + 1e-300);
      EXPECT_LE(std::fabs(t_o), params.rolling.mu_o * R * fn * (1 + 1e-12) + 1e-300);
      limited += t_r > params.rolling.mu_r * R * fn * (1 - 1e-9);
      EXPECT_NEAR(n_l.dot(lane3(in.xr, l)), 0.0, 1e-12 * (lane3(in.xr, l).norm() + 1e-300));
    }
  }
  EXPECT_GT(limited, 0);
  EXPECT_LT(limited, lanes);
}

LawParams rolling_params(Model model) {
  LawParams p = linear_law(1e5, 2e4, 100, 20, 0.3);
  p.model = model;
  p.hertz = {1.0e7, 0.3, 0.5, 2000.0};
  p.rolling = {2e4, 20.0, 0.1, 1e4, 10.0, 0.05};
  return p;
}
}  // namespace

TEST(RollingTorsion, OnTheLinearLaw) {
  compare_rolling<WithRollingTorsion<LinearSpringDashpot<true, true>>>(rolling_params(Model::Linear));
}
TEST(RollingTorsion, OnHertzMindlin) {
  compare_rolling<WithRollingTorsion<HertzMindlin<true, true>>>(rolling_params(Model::HertzMindlin));
}

TEST(HertzMindlin, FrictionAndDamping) { compare_hertz<true, true>(0.3); }
TEST(HertzMindlin, FrictionNoDamping) { compare_hertz<true, false>(0.3); }
TEST(HertzMindlin, Frictionless) { compare_hertz<false, true>(0.0); }
TEST(HertzMindlin, Undamped) { compare_hertz<false, false>(0.0); }

TEST(ContactLaw, FrictionAndDamping) { compare<true, true>(0.1); }
TEST(ContactLaw, FrictionNoDamping) { compare<true, false>(0.1); }
TEST(ContactLaw, Frictionless) { compare<false, true>(0.0); }
TEST(ContactLaw, BareSprings) { compare<false, false>(0.0); }
