// The pair list against brute force: every pair with |d| < (a_lo + skin) + a_hi (lo the lower key)
// and at least one owned member, once, in canonical (key_lo, key_hi) order, with its history found
// and oriented. Periodic grids of 3 and of 7 cells per axis (3 is where the cell offsets +1 and -1
// are the closest to meeting), and a rank's local grid that is not periodic along x, with ghosts.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <tuple>

#include "pardem/neighbors/pair_list.hpp"

using namespace pardem;

namespace {

// n particles of radii in [0.8, 1.2] at uniform random positions; along x only in [x0, x1)
// (fractions of the box); those with fractional x outside [own0, own1) become ghosts (stored last).
ParticleStore random_particles(const Box& box, int n, double x0, double x1, double own0, double own1,
                               unsigned seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  struct P {
    Vec3 x;
    double a;
    bool owned;
  };
  std::vector<P> ps;
  for (int k = 0; k < n; ++k) {
    const double fx = x0 + (x1 - x0) * u(g);
    const Vec3 x(fx * box.length(0), u(g) * box.length(1), u(g) * box.length(2));
    ps.push_back({x, 0.8 + 0.4 * u(g), fx >= own0 && fx < own1});
  }
  std::stable_partition(ps.begin(), ps.end(), [](const P& p) { return p.owned; });
  ParticleStore s;
  s.resize(static_cast<Index>(ps.size()));
  s.n_owned = static_cast<Index>(std::count_if(ps.begin(), ps.end(), [](const P& p) { return p.owned; }));
  for (size_t k = 0; k < ps.size(); ++k) {
    s.gid[k] = static_cast<GlobalId>((k * 7919) % ps.size());  // ids not in index order
    s.pos[k] = box.fixed(ps[k].x);
    s.key[k] = spatial_key(s.pos[k], s.gid[k]);
    s.radius[k] = ps[k].a;
  }
  return s;
}

// (lo, hi) of every listed pair, by brute force, in canonical order.
std::vector<std::pair<Index, Index>> brute_force(const ParticleStore& s, const Box& box, double skin) {
  std::vector<std::tuple<std::uint64_t, std::uint64_t, Index, Index>> found;
  for (Index i = 0; i < s.size(); ++i)
    for (Index j = i + 1; j < s.size(); ++j) {
      if (!s.owned(i) && !s.owned(j)) continue;
      const bool i_lo = s.key[i] < s.key[j];
      const Index lo = i_lo ? i : j, hi = i_lo ? j : i;
      const double cut = (s.radius[lo] + skin) + s.radius[hi];
      if (box.separation(s.pos[lo], s.pos[hi]).squaredNorm() < cut * cut)
        found.emplace_back(s.key[lo], s.key[hi], lo, hi);
    }
  std::sort(found.begin(), found.end());
  std::vector<std::pair<Index, Index>> out;
  for (const auto& [klo, khi, lo, hi] : found) out.emplace_back(lo, hi);
  return out;
}

void check(const ParticleStore& s, const Box& box, double skin, const std::array<double, 3>& begin,
           const std::array<double, 3>& width, const std::array<double, 3>& halo, int expect_cells_x) {
  CellGrid g;
  const double cutoff = 2 * 1.2 + skin;
  build_cells(s, box, cutoff, begin, width, halo, g);
  ASSERT_EQ(g.nlocal[0], expect_cells_x);
  const auto expected = brute_force(s, box, skin);
  ASSERT_GT(expected.size(), 50u);
  // Histories for every third expected pair, keyed by ids, spring oriented from the lower id.
  std::vector<HistoryRecord> history;
  for (size_t k = 0; k < expected.size(); k += 3) {
    const auto [lo, hi] = expected[k];
    HistoryRecord r;
    r.a = std::min(s.gid[lo], s.gid[hi]);
    r.b = std::max(s.gid[lo], s.gid[hi]);
    r.xi = Vec3(1.0 + k, 2.0, 3.0);
    r.state = kTouching;
    history.push_back(r);
  }
  const size_t listed = history.size();
  // Records of pairs that are not in the list: of ids this rank does not hold, and of a held id
  // with one it does not hold (a history keeps records of particles that left).
  for (GlobalId a : {GlobalId{0}, GlobalId{4000000}}) {
    HistoryRecord r;
    r.a = a;
    r.b = 5000000;
    r.xi = Vec3(9.0, 9.0, 9.0);
    r.state = kTouching;
    history.push_back(r);
  }
  sort_unique(history);
  PairList list;
  NeighborStats stats;
  build_pair_list(s, box, g, skin, history, list, stats);
  ASSERT_EQ(list.size(), expected.size());
  size_t wrong = 0, with_history = 0;
  for (size_t k = 0; k < list.size(); ++k) {
    if (list.lo[k] != expected[k].first || list.hi[k] != expected[k].second) ++wrong;
    if (list.state[k] == kTouching) {
      ++with_history;
      const HistoryRecord r = history_of(list, s, k);  // back to the id orientation
      const auto it = std::lower_bound(history.begin(), history.end(), r, history_less);
      ASSERT_TRUE(it != history.end() && it->a == r.a && it->b == r.b);
      EXPECT_EQ(it->xi, r.xi);
    } else {
      EXPECT_EQ(list.xi[k], Vec3::Zero());
    }
  }
  EXPECT_EQ(wrong, 0u);
  EXPECT_EQ(with_history, listed);
  EXPECT_EQ(stats.pairs, static_cast<std::int64_t>(list.size()));
}

}  // namespace

TEST(PairList, PeriodicThreeCellsPerAxisMatchesBruteForce) {
  const double skin = 0.2, cutoff = 2 * 1.2 + skin;
  const Box box(Vec3(3.3 * cutoff, 3.5 * cutoff, 3.1 * cutoff));
  const ParticleStore s = random_particles(box, 300, 0.0, 1.0, 0.0, 1.0, 1);
  check(s, box, skin, {0, 0, 0}, {1, 1, 1}, {0, 0, 0}, 3);
}

TEST(PairList, PeriodicSevenCellsPerAxisMatchesBruteForce) {
  const double skin = 0.3, cutoff = 2 * 1.2 + skin;
  const Box box(Vec3(7.2 * cutoff, 7.9 * cutoff, 7.5 * cutoff));
  const ParticleStore s = random_particles(box, 2500, 0.0, 1.0, 0.0, 1.0, 2);
  check(s, box, skin, {0, 0, 0}, {1, 1, 1}, {0, 0, 0}, 7);
}

// A rank owning x in [0.3, 0.6) of a box 12 cells long, with ghosts in halos of 0.1 on each side:
// its grid covers part of the axis (not periodic), and ghost-ghost pairs are left out.
TEST(PairList, LocalGridWithGhostsMatchesBruteForce) {
  const double skin = 0.2, cutoff = 2 * 1.2 + skin;
  const Box box(Vec3(12.4 * cutoff, 4.2 * cutoff, 4.6 * cutoff));
  const ParticleStore s = random_particles(box, 1500, 0.2, 0.7, 0.3, 0.6, 3);
  ASSERT_GT(s.n_ghost(), 100);
  check(s, box, skin, {0.3, 0, 0}, {0.3, 1, 1}, {0.1, 0, 0}, 9);
}
