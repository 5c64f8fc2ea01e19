// The METIS decomposition: a graph partition of the periodic cell grid. Ownership, ghosts and
// neighbour ranks are checked by brute force for an arbitrary cell -> rank table; the partition
// (contiguous, balanced, the same on every rank) and its rebalancing on real MPI ranks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "pardem/core/error.hpp"
#include "pardem/core/fixed_point.hpp"
#include "pardem/core/random.hpp"
#include "pardem/decomposition/factory.hpp"
#include "pardem/decomposition/metis.hpp"

using namespace pardem;

namespace {

FixedPos fixed(const Vec3& s) {
  FixedPos p;
  for (int a = 0; a < 3; ++a) p.c[a] = frac_to_fixed(s[a]);
  return p;
}

// Whether fractional coordinate x lies in slab i of n grown by h on both sides (periodic).
bool in_grown_slab(double x, int i, int n, double h) {
  const double lo = std::fmod(x - static_cast<double>(i) / n + 2.0, 1.0);
  return lo < 1.0 / n + h || lo > 1.0 - h;
}

// Each part of the table is one connected region of the 26-neighbour cell graph.
bool parts_connected(const std::array<int, 3>& cells, const std::vector<int>& table, int parts) {
  std::vector<std::int32_t> xadj, adj;
  metis::cell_graph(cells, xadj, adj);
  for (int r = 0; r < parts; ++r) {
    const auto first = std::find(table.begin(), table.end(), r);
    if (first == table.end()) return false;
    std::vector<bool> seen(table.size(), false);
    std::vector<int> stack{static_cast<int>(first - table.begin())};
    seen[static_cast<size_t>(stack[0])] = true;
    size_t reached = 0;
    while (!stack.empty()) {
      const int c = stack.back();
      stack.pop_back();
      ++reached;
      for (int e = xadj[c]; e < xadj[c + 1]; ++e)
        if (table[static_cast<size_t>(adj[e])] == r && !seen[static_cast<size_t>(adj[e])]) {
          seen[static_cast<size_t>(adj[e])] = true;
          stack.push_back(adj[e]);
        }
    }
    if (reached != static_cast<size_t>(std::count(table.begin(), table.end(), r))) return false;
  }
  return true;
}

}  // namespace

TEST(Metis, AnyTableGivesGhostsNeighboursAndExtentsByBruteForce) {
  const std::array<int, 3> cells{5, 4, 6};
  const int P = 4;
  Random rng(5);
  std::vector<int> table(5 * 4 * 6);
  for (auto& t : table) t = static_cast<int>(rng.uniform() * P);  // scattered parts: any map must work
  std::vector<MetisDecomposition> ranks;
  for (int r = 0; r < P; ++r) ranks.emplace_back(r, P, cells, table, 1);
  const std::array<double, 3> halo{0.15, 0.2, 0.1};
  for (int k = 0; k < 3000; ++k) {
    const Vec3 s(rng.uniform(), rng.uniform(), rng.uniform());
    const FixedPos p = fixed(s);
    const int owner = ranks[0].owner(p);
    const int cell = static_cast<int>(s[0] * 5) + 5 * (static_cast<int>(s[1] * 4) + 4 * static_cast<int>(s[2] * 6));
    ASSERT_EQ(owner, table[static_cast<size_t>(cell)]);
    std::vector<int> need;
    ranks[static_cast<size_t>(owner)].halo_ranks(p, halo, need);
    std::vector<bool> expect(P, false);  // ranks owning a cell whose grown region holds p
    for (int c = 0; c < static_cast<int>(table.size()); ++c) {
      const int i = c % 5, j = (c / 5) % 4, l = c / 20;
      if (in_grown_slab(s[0], i, 5, halo[0]) && in_grown_slab(s[1], j, 4, halo[1]) &&
          in_grown_slab(s[2], l, 6, halo[2]))
        expect[static_cast<size_t>(table[static_cast<size_t>(c)])] = true;
    }
    for (int r = 0; r < P; ++r) {
      if (r == owner) continue;
      EXPECT_EQ(std::count(need.begin(), need.end(), r), expect[static_cast<size_t>(r)] ? 1 : 0)
          << "rank " << r << " point " << s.transpose();
      if (expect[static_cast<size_t>(r)]) {  // a ghost's rank is a neighbour of the owner's
        const auto& nb = ranks[static_cast<size_t>(owner)].neighbor_ranks();
        EXPECT_TRUE(std::binary_search(nb.begin(), nb.end(), r));
      }
    }
    // The owner's extent holds p.
    for (int a = 0; a < 3; ++a) {
      double b, w;
      ranks[static_cast<size_t>(owner)].extent(a, b, w);
      EXPECT_LT(std::fmod(s[a] - b + 2.0, 1.0), w + 1e-12);
    }
  }
  for (int r = 0; r < P; ++r)
    for (int q : ranks[static_cast<size_t>(r)].neighbor_ranks()) {
      const auto& back = ranks[static_cast<size_t>(q)].neighbor_ranks();
      EXPECT_TRUE(std::binary_search(back.begin(), back.end(), r));
    }
  EXPECT_NO_THROW(ranks[0].check_halo({0.2, 0.25, 1.0 / 6}));
  EXPECT_THROW(ranks[0].check_halo({0.21, 0.1, 0.1}), Error);
}

TEST(Metis, RenumberingKeepsTheOldOwners) {
  const std::vector<int> old{0, 0, 1, 1, 2, 2, 2};
  const std::vector<std::int64_t> particles{1, 1, 1, 1, 1, 1, 1};
  // The same regions under other names come back under the old names.
  EXPECT_EQ(metis::renumber({2, 2, 0, 0, 1, 1, 1}, old, particles, 3), old);
  // A moved boundary: the part holding most of old part 2 is named 2.
  EXPECT_EQ(metis::renumber({1, 1, 1, 0, 0, 2, 2}, old, particles, 3), (std::vector<int>{0, 0, 0, 1, 1, 2, 2}));
}

TEST(Metis, UniformPartitionIsContiguousBalancedAndTheSameOnEveryRank) {
  Comm comm(MPI_COMM_WORLD);
  DecompositionRequest req;
  req.kind = DecompositionKind::Metis;
  req.smallest_box = Vec3(20.0, 17.0, 15.5);
  req.cutoff = 2.5;
  const auto dec = make_decomposition(req, comm);
  const auto& m = dynamic_cast<const MetisDecomposition&>(*dec);
  EXPECT_EQ(m.cells(), (std::array<int, 3>{8, 6, 6}));  // as narrow as the cutoff allows
  // A large dilute box: cells wider than the cutoff, about 512 per rank.
  EXPECT_EQ(MetisDecomposition::choose_cells(Vec3(120, 120, 120), 2.6, 4), (std::array<int, 3>{12, 12, 12}));
  std::vector<int> table = m.table(), lowest = table;
  MPI_Allreduce(MPI_IN_PLACE, lowest.data(), static_cast<int>(lowest.size()), MPI_INT, MPI_MIN, comm.raw());
  EXPECT_EQ(table, lowest);
  EXPECT_TRUE(parts_connected(m.cells(), table, comm.size()));
  for (int r = 0; r < comm.size(); ++r)
    EXPECT_LE(std::count(table.begin(), table.end(), r), 1.06 * table.size() / comm.size());
}

// Particles crowded into a corner: the cell-uniform start is far from balanced; one rebalance
// with the measured work brings every rank within 10 % of the mean.
TEST(Metis, RebalancingFollowsTheMeasuredWork) {
  Comm comm(MPI_COMM_WORLD);
  const std::array<int, 3> cells{10, 10, 10};
  std::unique_ptr<Decomposition> dec = MetisDecomposition::uniform(comm, cells, 1);
  Random rng(3);
  std::vector<FixedPos> all;
  for (int k = 0; k < 40000; ++k) {
    const bool crowd = k % 2 == 0;
    all.push_back(fixed(crowd ? Vec3(0.3 * rng.uniform(), 0.3 * rng.uniform(), rng.uniform())
                              : Vec3(rng.uniform(), rng.uniform(), rng.uniform())));
  }
  auto imbalance = [&](const Decomposition& d) {
    std::vector<double> load(static_cast<size_t>(comm.size()), 0.0);
    for (const auto& p : all) load[static_cast<size_t>(d.owner(p))] += 1 + 6;
    return *std::max_element(load.begin(), load.end()) / (std::accumulate(load.begin(), load.end(), 0.0) / load.size());
  };
  std::vector<FixedPos> mine;
  for (const auto& p : all)
    if (dec->owner(p) == comm.rank()) mine.push_back(p);
  const std::vector<std::int64_t> work(mine.size(), 6);
  const auto next = dec->rebalanced(comm, mine.data(), work.data(), static_cast<Index>(mine.size()));
  ASSERT_TRUE(next);
  if (comm.size() > 1) {
    EXPECT_GT(imbalance(*dec), 1.3);
  }
  EXPECT_LT(imbalance(*next), 1.1);
  const auto& m = dynamic_cast<const MetisDecomposition&>(*next);
  EXPECT_TRUE(parts_connected(cells, m.table(), comm.size()));
  // The grid does not rebalance.
  CartesianDecomposition grid(comm.rank(), {comm.size(), 1, 1});
  EXPECT_FALSE(grid.rebalanced(comm, mine.data(), work.data(), static_cast<Index>(mine.size())));
}

// The imbalance is measured in pair-list entries, so that is what a rebalance balances: particles
// spread evenly, but those in x < 0.3 (a dense region) have 8 entries each and the others none (a
// dilute gas). With 1 per particle added to the weight, the rank of the dilute side got too few
// entries and the others too many (1.20 times the mean on 3 ranks); weighted by the entries alone,
// every rank is within 10 % of the mean.
TEST(Metis, RebalancingBalancesPairWorkNotParticles) {
  Comm comm(MPI_COMM_WORLD);
  const std::array<int, 3> cells{10, 10, 10};
  std::unique_ptr<Decomposition> dec = MetisDecomposition::uniform(comm, cells, 1);
  Random rng(5);
  std::vector<FixedPos> all;
  std::vector<std::int64_t> entries;
  for (int k = 0; k < 40000; ++k) {
    const Vec3 s(rng.uniform(), rng.uniform(), rng.uniform());
    all.push_back(fixed(s));
    entries.push_back(s[0] < 0.3 ? 8 : 0);
  }
  std::vector<FixedPos> mine;
  std::vector<std::int64_t> work;
  for (size_t k = 0; k < all.size(); ++k) {
    if (dec->owner(all[k]) != comm.rank()) continue;
    mine.push_back(all[k]);
    work.push_back(entries[k]);
  }
  const auto next = dec->rebalanced(comm, mine.data(), work.data(), static_cast<Index>(mine.size()));
  ASSERT_TRUE(next);
  std::vector<double> pairs(static_cast<size_t>(comm.size()), 0.0), particles(pairs.size(), 0.0);
  for (size_t k = 0; k < all.size(); ++k) {
    pairs[static_cast<size_t>(next->owner(all[k]))] += static_cast<double>(entries[k]);
    particles[static_cast<size_t>(next->owner(all[k]))] += 1;
  }
  const double mean = std::accumulate(pairs.begin(), pairs.end(), 0.0) / comm.size();
  EXPECT_LT(*std::max_element(pairs.begin(), pairs.end()) / mean, 1.1);
  // (and so the particles are not balanced: the rank with the dilute side has the most)
  if (comm.size() > 1) {
    const double pmean = std::accumulate(particles.begin(), particles.end(), 0.0) / comm.size();
    EXPECT_GT(*std::max_element(particles.begin(), particles.end()) / pmean, 1.2);
  }
}
