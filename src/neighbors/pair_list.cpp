#include <algorithm>
#include <numeric>

#include "pardem/neighbors/pair_list.hpp"

namespace pardem {

namespace {

// The records whose lower id is `a`: [first, last) of the sorted history.
std::pair<size_t, size_t> records_of(const std::vector<HistoryRecord>& h, GlobalId a) {
  HistoryRecord probe;
  probe.a = a;
  probe.b = 0;
  const auto first = std::lower_bound(h.begin(), h.end(), probe, history_less);
  auto last = first;
  while (last != h.end() && last->a == a) ++last;
  return {static_cast<size_t>(first - h.begin()), static_cast<size_t>(last - h.begin())};
}

// Cell c + d (d in {-1, 0, 1}) along an axis of n cells: wrapped when periodic, -1 when outside. The
// same cells as (c + d + n) % n, by comparisons: the 39 integer divisions per particle of % were
// a visible part of the rebuild.
int adjacent_cell(int c, int d, int n, bool periodic) {
  const int x = c + d;
  if (x < 0) return periodic ? x + n : -1;
  if (x >= n) return periodic ? x - n : -1;
  return x;
}

// The cell members' keys, positions and radii, copied into cell order: a cell's candidates are
// then read from consecutive memory, not from wherever their indices point (-4 % rebuild time;
// with a row's three cells scanned as one range, -16 %: docs/performance.md, issue 15).
struct CellOrdered {
  std::vector<std::uint64_t> key;
  std::vector<FixedPos> pos;
  std::vector<double> radius;
};
CellOrdered cell_ordered(const ParticleStore& s, const CellGrid& g) {
  const size_t nm = g.members.size();
  CellOrdered c{std::vector<std::uint64_t>(nm), std::vector<FixedPos>(nm), std::vector<double>(nm)};
  for (size_t m = 0; m < nm; ++m) {
    const Index j = g.members[m];
    c.key[m] = s.key[j];
    c.pos[m] = s.pos[j];
    c.radius[m] = s.radius[j];
  }
  return c;
}

}  // namespace

void build_pair_list(const ParticleStore& s, const Box& box, const CellGrid& g, double skin,
                     const std::vector<HistoryRecord>& history, PairList& list, NeighborStats& stats) {
  list.clear();
  const Index n = s.size();
  std::vector<Index> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](Index x, Index y) { return s.key[x] < s.key[y]; });
  // Each particle's records as the lower id (a), found once; a pair's lookup is then a scan of
  // the few records of its lower id, not a binary search per pair.
  std::vector<std::pair<size_t, size_t>> range(static_cast<size_t>(n));
  for (Index i = 0; i < n; ++i) range[static_cast<size_t>(i)] = records_of(history, s.gid[i]);
  auto lookup = [&](Index x, Index y) -> const HistoryRecord* {
    const bool xa = s.gid[x] < s.gid[y];
    const auto [first, last] = range[static_cast<size_t>(xa ? x : y)];
    const GlobalId b = xa ? s.gid[y] : s.gid[x];
    for (size_t q = first; q < last; ++q)
      if (history[q].b == b) return &history[q];
    return nullptr;
  };

  const CellOrdered cells = cell_ordered(s, g);
  const std::uint64_t* ckey = cells.key.data();
  const FixedPos* cpos = cells.pos.data();
  std::vector<Index> partners;
  std::int64_t candidates = 0;
  for (Index i : order) {
    const int c = g.local_cell(s.pos[i]);
    int l[3] = {c % g.nlocal[0], (c / g.nlocal[0]) % g.nlocal[1], c / (g.nlocal[0] * g.nlocal[1])};
    partners.clear();
    const std::uint64_t ki = s.key[i];
    const bool owned_i = s.owned(i);
    const FixedPos& pi = s.pos[i];
    const double ri = s.radius[i] + skin;
    // Members [m0, m1) of the cell-ordered copies as i's candidates.
    auto scan = [&](Index m0, Index m1) {
      for (Index m = m0; m < m1; ++m) {
        if (ckey[m] <= ki) continue;  // each pair once, from its lower key
        const Index j = g.members[m];
        if (!owned_i && !s.owned(j)) continue;
        ++candidates;
        const double cut = ri + cells.radius[m];
        if (box.separation(pi, cpos[m]).squaredNorm() < cut * cut) partners.push_back(j);
      }
    };
    for (int dz = -1; dz <= 1; ++dz) {
      const int z = adjacent_cell(l[2], dz, g.nlocal[2], g.periodic[2]);
      if (z < 0) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        const int y = adjacent_cell(l[1], dy, g.nlocal[1], g.periodic[1]);
        if (y < 0) continue;
        const int row = g.nlocal[0] * (y + g.nlocal[1] * z);
        if (l[0] >= 1 && l[0] + 1 < g.nlocal[0]) {  // the row's three cells, not wrapped: consecutive members
          scan(g.cell_begin[row + l[0] - 1], g.cell_begin[row + l[0] + 2]);
          continue;
        }
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = adjacent_cell(l[0], dx, g.nlocal[0], g.periodic[0]);
          if (x >= 0) scan(g.cell_begin[row + x], g.cell_begin[row + x + 1]);
        }
      }
    }
    std::sort(partners.begin(), partners.end(), [&](Index x, Index y) { return s.key[x] < s.key[y]; });
    for (Index j : partners) {
      list.lo.push_back(i);
      list.hi.push_back(j);
      const GlobalId gi = s.gid[i], gj = s.gid[j];
      const HistoryRecord* r = lookup(i, j);
      if (r) {
        list.xi.push_back(gi < gj ? r->xi : Vec3(-r->xi));
        list.state.push_back(r->state);
      } else {
        list.xi.push_back(Vec3::Zero());
        list.state.push_back(0);
      }
    }
  }
  stats.pairs = static_cast<std::int64_t>(list.size());
  stats.candidates = candidates;
  stats.cells = static_cast<std::int64_t>(g.cell_begin.size()) - 1;
}

HistoryRecord history_of(const PairList& list, const ParticleStore& s, size_t k) {
  const GlobalId gi = s.gid[list.lo[k]], gj = s.gid[list.hi[k]];
  HistoryRecord r;
  r.a = std::min(gi, gj);
  r.b = std::max(gi, gj);
  r.xi = gi < gj ? list.xi[k] : Vec3(-list.xi[k]);
  r.state = list.state[k];
  return r;
}

void extract_history(const PairList& list, const ParticleStore& s, std::vector<HistoryRecord>& out) {
  for (size_t k = 0; k < list.size(); ++k)
    if (list.state[k] & kTouching) out.push_back(history_of(list, s, k));
}

}  // namespace pardem
