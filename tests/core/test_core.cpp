// Core building blocks: exact summation, fixed-point positions, random numbers, strain paths,
// invariants, spatial keys, the Cartesian decomposition.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <limits>
#include <cmath>
#include <cstring>
#include <numeric>
#include <set>

#include "pardem/analysis/global_quantities.hpp"
#include "pardem/box/box.hpp"
#include "pardem/box/strain_path.hpp"
#include "pardem/core/error.hpp"
#include "pardem/core/exact_sum.hpp"
#include "pardem/core/fixed_point.hpp"
#include "pardem/core/random.hpp"
#include "pardem/decomposition/decomposition.hpp"
#include "pardem/neighbors/pair_list.hpp"

using namespace pardem;

TEST(ExactSum, OrderDoesNotChangeTheBits) {
  Random rng(5);
  std::vector<double> x(20000);
  for (auto& v : x) v = (rng.uniform() - 0.5) * std::pow(10.0, 12 * rng.uniform() - 6);
  ExactAccumulator a, b;
  for (double v : x) a.add(v);
  std::vector<size_t> order(x.size());
  std::iota(order.begin(), order.end(), 0);
  std::reverse(order.begin(), order.end());
  std::swap(order[5], order[17000]);
  for (size_t i : order) b.add(x[i]);
  const double va = a.value(), vb = b.value();
  EXPECT_EQ(0, std::memcmp(&va, &vb, sizeof(double)));
  long double ref = 0;
  for (double v : x) ref += v;
  EXPECT_NEAR(va, static_cast<double>(ref), 1e-9 * std::abs(va) + 1e-12);
  // A plain double sum in the two orders usually differs: that is the point.
  EXPECT_FALSE(a.overflow());
}

TEST(ExactSum, CancellationAndRounding) {
  ExactAccumulator a;
  a.add(1e300);
  a.add(1.0);
  a.add(-1e300);
  EXPECT_EQ(a.value(), 1.0);  // exact, where a double sum gives 0
  ExactAccumulator b;
  for (int k = 0; k < 10; ++k) b.add(0.1);
  EXPECT_EQ(b.value(), 1.0);  // the correctly rounded sum of ten doubles 0.1 (plain sum: 0.9999999999999999)
  ExactAccumulator c;
  c.add(-2.5);
  c.add(-0.25);
  EXPECT_EQ(c.value(), -2.75);
  ExactAccumulator z;
  EXPECT_EQ(z.value(), 0.0);
  z.add(std::nan(""));
  EXPECT_TRUE(z.overflow());
  ExactAccumulator m1, m2;
  m1.add(3.0);
  m2.add(-1.0);
  m1.merge(m2);
  EXPECT_EQ(m1.value(), 2.0);
}

// The accumulator's first add() (frexp/ldexp, one 128-bit product), kept as the reference that
// the bit-level add() must match limb for limb after normalisation.
struct ReferenceAccumulator {
  std::array<std::int64_t, ExactAccumulator::kLimbs> limb{};
  bool flag = false;
  void add(double x) {
    if (x == 0.0) return;
    if (!std::isfinite(x)) {
      flag = true;
      return;
    }
    int e = 0;
    const double m = std::frexp(x, &e);
    std::int64_t mi = static_cast<std::int64_t>(std::ldexp(m, 53));
    int p = e - 53 - ExactAccumulator::kMinExp;
    if (p < 0) {
      if (p <= -63) return;
      mi /= (std::int64_t(1) << -p);
      p = 0;
      if (mi == 0) return;
    }
    const int li = p >> 5;
    if (li + 2 >= ExactAccumulator::kLimbs) {
      flag = true;
      return;
    }
    __extension__ __int128 v = static_cast<__int128>(mi) * (static_cast<__int128>(1) << (p & 31));
    limb[li] += static_cast<std::int64_t>(v & 0xffffffff);
    v >>= 32;
    limb[li + 1] += static_cast<std::int64_t>(v & 0xffffffff);
    v >>= 32;
    limb[li + 2] += static_cast<std::int64_t>(v);
  }
  void normalize() {
    for (int k = 0; k + 1 < ExactAccumulator::kLimbs; ++k) {
      const std::int64_t carry = limb[k] >> 32;
      limb[k] -= carry * (std::int64_t(1) << 32);
      limb[k + 1] += carry;
    }
  }
};

TEST(ExactSum, BitLevelAddMatchesTheFrexpReference) {
  // Every exponent range the accumulator meets: ordinary, tiny (truncated below 2^-400, also
  // partly), subnormal, out of range (overflow flag), both signs, exact zeros, one at a time
  // and in long mixed sums.
  Random rng(11);
  std::vector<double> x;
  for (int k = 0; k < 200000; ++k) {
    const double mag = std::ldexp(1.0 + rng.uniform(), static_cast<int>(std::floor(900 * rng.uniform())) - 470);
    x.push_back(rng.uniform() < 0.5 ? -mag : mag);
  }
  for (int e = -470; e <= -330; ++e) x.push_back(-std::ldexp(1.0 + rng.uniform(), e));  // around 2^-400
  for (double v : {0.0, -0.0, 5e-324, -5e-324, 2.2250738585072014e-308, -1.0e-310, 1.0, -1.0, 0.1,
                   std::ldexp(1.0, -400), -std::ldexp(1.0, -401), std::ldexp(1.0, -453), 1e300, -1e200,
                   std::ldexp(1.0, 431), -std::ldexp(1.0, 432)})
    x.push_back(v);
  for (size_t i = 0; i < x.size(); ++i) {
    ExactAccumulator one;
    ReferenceAccumulator ref_one;
    one.add(x[i]);
    ref_one.add(x[i]);
    one.normalize();
    ref_one.normalize();
    ASSERT_EQ(one.overflow(), ref_one.flag) << "x = " << x[i];
    ASSERT_TRUE(one.limbs() == ref_one.limb) << "x = " << x[i];
  }
  ExactAccumulator sum;
  ReferenceAccumulator ref;
  for (double v : x)
    if (std::fabs(v) < 1e100) {
      sum.add(v);
      ref.add(v);
    }
  sum.normalize();
  ref.normalize();
  EXPECT_TRUE(sum.limbs() == ref.limb);
  EXPECT_FALSE(sum.overflow());
  ExactAccumulator special;
  special.add(std::numeric_limits<double>::infinity());
  EXPECT_TRUE(special.overflow());
}

TEST(FixedPoint, WrapMinimumImageAndSlabs) {
  EXPECT_EQ(frac_to_fixed(0.5), std::uint64_t(1) << 63);
  EXPECT_EQ(frac_to_fixed(1.25), std::uint64_t(1) << 62);   // wrapped
  EXPECT_EQ(frac_to_fixed(-0.75), std::uint64_t(1) << 62);  // wrapped
  const std::uint64_t a = frac_to_fixed(0.01), b = frac_to_fixed(0.99);
  EXPECT_NEAR(fixed_delta(a, b) * kTwoPowMinus64, 0.02, 1e-15);  // through the periodic face
  EXPECT_NEAR(fixed_delta(b, a) * kTwoPowMinus64, -0.02, 1e-15);
  const Box box(Vec3(10, 20, 30));
  const Vec3 d = box.separation(box.fixed(Vec3(0.1, 19.9, 15)), box.fixed(Vec3(9.9, 0.1, 14)));
  EXPECT_NEAR(d[0], 0.2, 1e-13);
  EXPECT_NEAR(d[1], -0.2, 1e-13);
  EXPECT_NEAR(d[2], 1.0, 1e-13);
  for (unsigned n : {1u, 2u, 3u, 7u}) {
    for (unsigned k = 0; k < n; ++k) {
      const std::uint64_t begin = fixed_slab_begin(k, n);
      EXPECT_EQ(fixed_slab(begin, n), k);
      if (k > 0) {
        EXPECT_EQ(fixed_slab(begin - 1, n), k - 1);
      }
    }
  }
  // Advancing and coming back is exact.
  std::uint64_t u = frac_to_fixed(0.3);
  const std::uint64_t start = u;
  u = fixed_advance(u, 0.123456, kTwoPow64 / 10.0);
  u = fixed_advance(u, -0.123456, kTwoPow64 / 10.0);
  EXPECT_EQ(u, start);
}

TEST(RandomNumbers, ReproducibleAndDistributed) {
  Random a(42), b(42), c(43);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(a.next(), b.next());
  EXPECT_NE(a.next(), c.next());
  Random r(2);
  double s = 0, s2 = 0, umin = 1, umax = 0, um = 0;
  const int n = 2000000;  // standard errors: mean 7e-4, variance 1e-3; tolerances are 5 of them
  for (int k = 0; k < n; ++k) {
    const double g = r.normal();
    s += g;
    s2 += g * g;
  }
  for (int k = 0; k < n; ++k) {
    const double u = r.uniform();
    umin = std::min(umin, u);
    umax = std::max(umax, u);
    um += u;
  }
  EXPECT_GE(umin, 0.0);
  EXPECT_LT(umax, 1.0);
  EXPECT_NEAR(um / n, 0.5, 1e-3);
  EXPECT_NEAR(s / n, 0.0, 3.5e-3);
  EXPECT_NEAR(s2 / n, 1.0, 5e-3);
}

TEST(StrainPath, CosineCycleAndAmplitudes) {
  EXPECT_NEAR(amplitude_for_volume_ratio(Vec3(0, 0, 1), 0.66 / 0.82), 1 - 0.66 / 0.82, 1e-14);
  EXPECT_NEAR(amplitude_for_volume_ratio(Vec3(1, 1, 1), 0.5), 1 - std::cbrt(0.5), 1e-14);
  CosineCycle c;
  c.L0 = Vec3(10, 10, 10);
  c.e = Vec3(0, 0, 1 - 0.66 / 0.82);
  c.period = 100;
  EXPECT_NEAR(c.lengths(0.5)[2], 10 * 0.66 / 0.82, 1e-13);
  EXPECT_NEAR(c.lengths(1.0)[2], 10.0, 1e-13);
  EXPECT_EQ(c.lengths(0.3)[0], 10.0);
  EXPECT_NEAR(c.strain_rate(0.0)[2], 0.0, 1e-15);
  EXPECT_NEAR(c.strain_rate(0.5)[2], 0.0, 1e-15);
  EXPECT_GT(c.strain_rate(0.25)[2], 0.0);  // compression
  EXPECT_LT(c.strain_rate(0.75)[2], 0.0);  // extension
  // physics.md 3: with v0 = 0.66, tau = 0.17 gives eps_zz of about 5 %.
  EXPECT_NEAR(engineering_strain(c.lengths(0.17), c.L0)[2], 0.0505, 5e-4);
  EXPECT_NEAR(deviatoric_strain(Vec3(0, 0, 0.05)), 0.05, 1e-15);
  EXPECT_NEAR(deviatoric_strain(Vec3(0.02, 0.02, 0.02)), 0.0, 1e-15);
  // The half-cosine ramp ends exactly at its target, with zero rate at both ends.
  const Vec3 a(30, 30, 30), b(20, 20, 20);
  EXPECT_EQ(half_cosine_lengths(a, b, 50.0, 50.0), b);
  EXPECT_NEAR(half_cosine_rate(a, b, 0.0, 50.0)[0], 0.0, 1e-15);
  EXPECT_GT(half_cosine_rate(a, b, 25.0, 50.0)[0], 0.0);
}

TEST(Invariants, DeviatoricMagnitudeAndSign) {
  Mat3 m = Mat3::Zero();
  m.diagonal() << 1.0, 1.0, 4.0;
  EXPECT_NEAR(deviatoric_magnitude(m), 3.0, 1e-14);  // sqrt(3 J2) = |s_zz - s_xx|
  EXPECT_EQ(deviatoric_sign(m), 1.0);
  m.diagonal() << 4.0, 4.0, 1.0;
  EXPECT_EQ(deviatoric_sign(m), -1.0);
  EXPECT_NEAR(deviatoric_magnitude(Mat3::Identity() * 7.0), 0.0, 1e-14);
  Mat3 shear = Mat3::Zero();
  shear(0, 1) = shear(1, 0) = 1.0;
  EXPECT_NEAR(deviatoric_magnitude(shear), std::sqrt(3.0), 1e-14);
}

TEST(SpatialKey, UniqueAndLocal) {
  const Box box(Vec3(1, 1, 1));
  std::set<std::uint64_t> keys;
  for (GlobalId id = 0; id < 100; ++id) keys.insert(spatial_key(box.fixed(Vec3(0.5, 0.5, 0.5)), id));
  EXPECT_EQ(keys.size(), 100u);  // same place, different ids: distinct keys, ordered by id
  const auto k1 = spatial_key(box.fixed(Vec3(0.1, 0.1, 0.1)), 7);
  const auto k2 = spatial_key(box.fixed(Vec3(0.9, 0.9, 0.9)), 3);
  EXPECT_LT(k1, k2);  // space first, id second
}

TEST(Decomposition, ChooseDimsPrefersTheFixedAxesAndChecksWidths) {
  const Vec3 box(40, 40, 31);  // the paper's box at maximum compression
  EXPECT_EQ(CartesianDecomposition::choose_dims(1, box, 2.5), (std::array<int, 3>{1, 1, 1}));
  EXPECT_EQ(CartesianDecomposition::choose_dims(2, box, 2.5), (std::array<int, 3>{2, 1, 1}));
  EXPECT_EQ(CartesianDecomposition::choose_dims(3, box, 2.5), (std::array<int, 3>{3, 1, 1}));
  const auto d4 = CartesianDecomposition::choose_dims(4, box, 2.5);
  EXPECT_EQ(d4[0] * d4[1] * d4[2], 4);
  EXPECT_EQ(d4[2], 1);  // never cut the compressed axis when another will do
  EXPECT_THROW(CartesianDecomposition::choose_dims(64, Vec3(10, 10, 10), 2.6), Error);  // 4 x 4 x 4 is 2.5 wide
}

TEST(Decomposition, OwnersHalosAndNeighborsAgree) {
  const std::array<int, 3> dims{2, 2, 1};
  const std::array<double, 3> halo{0.05, 0.05, 0.05};
  std::vector<CartesianDecomposition> ranks;
  for (int r = 0; r < 4; ++r) ranks.emplace_back(r, dims);
  Random rng(9);
  for (int k = 0; k < 2000; ++k) {
    const Vec3 s(rng.uniform(), rng.uniform(), rng.uniform());
    FixedPos p;
    for (int a = 0; a < 3; ++a) p.c[a] = frac_to_fixed(s[a]);
    const int owner = ranks[0].owner(p);
    for (const auto& d : ranks) EXPECT_EQ(d.owner(p), owner);  // one answer everywhere
    std::vector<int> need;
    ranks[owner].halo_ranks(p, halo, need);
    EXPECT_EQ(std::count(need.begin(), need.end(), owner), 0);
    // Rank r needs p iff p lies within the halo of r's region (checked by brute force on the
    // periodic distance to the region along each axis).
    for (int r = 0; r < 4; ++r) {
      if (r == owner) continue;
      bool inside = true;
      for (int a = 0; a < 3; ++a) {
        double b, w;
        ranks[r].extent(a, b, w);
        if (w >= 1.0) continue;
        double lo = std::fmod(s[a] - b + 2.0, 1.0);  // position relative to the region start
        const bool in = lo < w + halo[a] || lo > 1.0 - halo[a];
        inside = inside && in;
      }
      EXPECT_EQ(std::count(need.begin(), need.end(), r) == 1, inside) << "rank " << r << " point " << s.transpose();
    }
  }
  for (int r = 0; r < 4; ++r)
    for (int q : ranks[r].neighbor_ranks()) {
      const auto& back = ranks[q].neighbor_ranks();
      EXPECT_NE(std::find(back.begin(), back.end(), r), back.end());
    }
  CartesianDecomposition narrow(0, {4, 1, 1});
  EXPECT_THROW(narrow.check_halo({0.3, 0.0, 0.0}), Error);
}
