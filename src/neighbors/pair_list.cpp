#include <algorithm>
#include <numeric>
#include <stdexcept>

#include "pardem/neighbors/pair_list.hpp"

#include "pardem/core/radix_sort.hpp"

namespace pardem {

namespace {

// Cell c + d (d in {-1, 0, 1}) along an axis of n cells: wrapped when periodic, -1 when outside. The
// same cells as (c + d + n) % n, by comparisons: the 39 integer divisions per particle of % were
// a visible part of the rebuild.
int adjacent_cell(int c, int d, int n, bool periodic) {
  const int x = c + d;
  if (x < 0) return periodic ? x + n : -1;
  if (x >= n) return periodic ? x - n : -1;
  return x;
}

// What the candidate loop reads of each cell member, copied into cell order so that a cell's
// members are consecutive memory (-4 % rebuild time; with a row's three cells scanned as one
// range, -16 %: docs/performance.md, issue 15): position, radius, radius + skin, the member's
// place in key order, and whether it is owned.
struct CellOrdered {
  std::vector<FixedPos> pos;
  std::vector<double> radius, reach;
  std::vector<std::uint32_t> place;
  std::vector<std::uint8_t> owned;
};
CellOrdered cell_ordered(const ParticleStore& s, const CellGrid& g, const std::vector<std::uint32_t>& place,
                         double skin) {
  const size_t nm = g.members.size();
  CellOrdered c{std::vector<FixedPos>(nm), std::vector<double>(nm), std::vector<double>(nm),
                std::vector<std::uint32_t>(nm), std::vector<std::uint8_t>(nm)};
  for (size_t m = 0; m < nm; ++m) {
    const Index j = g.members[m];
    c.pos[m] = s.pos[j];
    c.radius[m] = s.radius[j];
    c.reach[m] = s.radius[j] + skin;
    c.place[m] = place[static_cast<size_t>(j)];
    c.owned[m] = s.owned(j) ? 1 : 0;
  }
  return c;
}

// Each particle's records as the lower id a: [first, last) of the sorted history, found in one
// walk of the history along the particles sorted by id (a binary search per particle was 9 % of
// the rebuild at N = 9261).
using RecordRange = std::pair<std::uint32_t, std::uint32_t>;  // (a rank's records: fewer than 2^32)
template <class R>
std::vector<RecordRange> records_by_particle(const ParticleStore& s, const std::vector<R>& history) {
  const size_t n = static_cast<size_t>(s.size());
  std::vector<std::uint64_t> by_id(n);
  for (size_t i = 0; i < n; ++i) by_id[i] = static_cast<std::uint64_t>(s.gid[i]) << 32 | i;
  radix_sort(by_id, [](std::uint64_t v) { return v; });
  std::vector<RecordRange> range(n);
  size_t h = 0, last = 0;
  for (size_t q = 0; q < n; ++q) {
    const GlobalId a = static_cast<GlobalId>(by_id[q] >> 32);
    if (q > 0 && a == static_cast<GlobalId>(by_id[q - 1] >> 32)) {  // the same id twice: the same records
      range[by_id[q] & 0xFFFFFFFFu] = range[by_id[q - 1] & 0xFFFFFFFFu];
      continue;
    }
    while (h < history.size() && history[h].a < a) ++h;
    last = h;
    while (last < history.size() && history[last].a == a) ++last;
    range[by_id[q] & 0xFFFFFFFFu] = {static_cast<std::uint32_t>(h), static_cast<std::uint32_t>(last)};
    h = last;
  }
  return range;
}

// The pairs of touching-range candidates as (place of the lower key) << 32 | (place of the
// higher), over half of each member's 27-cell neighbourhood: the rest of its own cell, the next
// cell along x, the row above it (y + 1) and the nine cells of the layer above (z + 1). Every
// pair of adjacent cells is then visited once (the offsets d and -d are distinct cells on a grid
// of at least 3 cells per axis), with no key comparison per member. The cut is that of the lower
// key's side, (a_lo + skin) + a_hi, whichever member found the pair: the same pairs as a scan of
// all 27 cells from the lower key.
std::vector<std::uint64_t> candidate_pairs(const CellGrid& g, const CellOrdered& c, const Box& box,
                                           std::int64_t& candidates) {
  std::vector<std::uint64_t> pairs;
  const FixedPos* __restrict pos = c.pos.data();
  const double* __restrict radius = c.radius.data();
  const double* __restrict reach = c.reach.data();
  const std::uint32_t* __restrict place = c.place.data();
  const std::uint8_t* __restrict owned = c.owned.data();
  const int nx = g.nlocal[0], ny = g.nlocal[1], nz = g.nlocal[2];
  std::int64_t tested = 0;
  // Members [m0, m1) as partners of member mi.
  auto scan = [&](Index mi, Index m0, Index m1) {
    const FixedPos pi = pos[mi];
    const std::uint32_t qi = place[mi];
    const bool owned_i = owned[mi] != 0;
    tested += m1 - m0;
    for (Index m = m0; m < m1; ++m) {
      if (!owned_i && !owned[m]) continue;  // ghost-ghost pairs belong to other ranks
      const bool i_lower = qi < place[m];
      const double cut = i_lower ? reach[mi] + radius[m] : reach[m] + radius[mi];
      if (box.separation(pi, pos[m]).squaredNorm() < cut * cut) {
        const std::uint64_t lo = i_lower ? qi : place[m], hi = i_lower ? place[m] : qi;
        pairs.push_back(lo << 32 | hi);
      }
    }
  };
  // Cells (x - 1 .. x + 1, y, z) of member mi, each once even where the row wraps.
  auto scan_row = [&](Index mi, int x, int y, int z) {
    if (y < 0 || z < 0) return;
    const int row = nx * (y + ny * z);
    if (x >= 1 && x + 1 < nx) {  // the row's three cells, not wrapped: consecutive members
      scan(mi, g.cell_begin[row + x - 1], g.cell_begin[row + x + 2]);
      return;
    }
    for (int dx = -1; dx <= 1; ++dx) {
      const int cx = adjacent_cell(x, dx, nx, g.periodic[0]);
      if (cx >= 0) scan(mi, g.cell_begin[row + cx], g.cell_begin[row + cx + 1]);
    }
  };
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        const int cell = x + nx * (y + ny * z);
        const int xn = adjacent_cell(x, 1, nx, g.periodic[0]);
        const int yn = adjacent_cell(y, 1, ny, g.periodic[1]);
        const int zn = adjacent_cell(z, 1, nz, g.periodic[2]);
        const int row = nx * (y + ny * z);
        for (Index mi = g.cell_begin[cell]; mi < g.cell_begin[cell + 1]; ++mi) {
          if (xn == x + 1)  // the rest of the cell and the next one: consecutive members
            scan(mi, mi + 1, g.cell_begin[cell + 2]);
          else {
            scan(mi, mi + 1, g.cell_begin[cell + 1]);
            if (xn >= 0) scan(mi, g.cell_begin[row + xn], g.cell_begin[row + xn + 1]);
          }
          scan_row(mi, x, yn, z);
          for (int dy = -1; dy <= 1; ++dy) scan_row(mi, x, adjacent_cell(y, dy, ny, g.periodic[1]), zn);
        }
      }
  candidates = tested;
  return pairs;
}

}  // namespace

template <class R>
void build_pair_list(const ParticleStore& s, const Box& box, const CellGrid& g, double skin,
                     const std::vector<R>& history, PairList& list, NeighborStats& stats) {
  const bool rolling = list.rolling;
  if (rolling && !R::kRolling) throw std::logic_error("build_pair_list: rolling springs need HistoryRecords");
  list = PairList{};  // freed, then sized exactly below: a cleared list kept up to twice its entries
  list.rolling = rolling;
  const Index n = s.size();
  std::vector<Index> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](Index x, Index y) { return s.key[x] < s.key[y]; });
  {
    // The pairs in canonical order: by the lower key's place, then the higher's.
    std::vector<std::uint32_t> place(static_cast<size_t>(n));
    for (size_t q = 0; q < order.size(); ++q) place[static_cast<size_t>(order[q])] = static_cast<std::uint32_t>(q);
    std::int64_t candidates = 0;
    std::vector<std::uint64_t> pairs = candidate_pairs(g, cell_ordered(s, g, place, skin), box, candidates);
    std::vector<std::uint32_t>().swap(place);
    radix_sort(pairs, [](std::uint64_t v) { return v; });
    list.lo.resize(pairs.size());
    list.hi.resize(pairs.size());
    for (size_t k = 0; k < pairs.size(); ++k) {
      list.lo[k] = order[pairs[k] >> 32];
      list.hi[k] = order[pairs[k] & 0xFFFFFFFFu];
    }
    stats.candidates = candidates;
  }  // (the candidates are freed before the springs are made: a rebuild's peak memory)
  std::vector<Index>().swap(order);
  // A pair's lookup is a scan of the few records of its lower id (a), found once per particle.
  const std::vector<RecordRange> range = records_by_particle(s, history);
  auto lookup = [&](Index x, Index y) -> const R* {
    const bool xa = s.gid[x] < s.gid[y];
    const auto [first, last] = range[static_cast<size_t>(xa ? x : y)];
    const GlobalId b = xa ? s.gid[y] : s.gid[x];
    for (size_t q = first; q < last; ++q)
      if (history[q].b == b) return &history[q];
    return nullptr;
  };
  const size_t np = list.lo.size();
  list.xi.resize(np);
  list.state.resize(np);
  if (rolling) {
    list.xr.resize(np);
    list.xo.resize(np);
  }
  for (size_t k = 0; k < np; ++k) {
    const Index i = list.lo[k], j = list.hi[k];
    const R* r = lookup(i, j);
    list.xi[k] = r ? (s.gid[i] < s.gid[j] ? r->xi : Vec3(-r->xi)) : Vec3::Zero();
    list.state[k] = r ? r->state : 0;
    if constexpr (R::kRolling) {
      if (rolling) {
        list.xr[k] = r ? r->xr : Vec3::Zero();
        list.xo[k] = r ? r->xo : 0.0;
      }
    }
  }
  stats.pairs = static_cast<std::int64_t>(list.size());
  stats.cells = static_cast<std::int64_t>(g.cell_begin.size()) - 1;
}
template void build_pair_list(const ParticleStore&, const Box&, const CellGrid&, double,
                              const std::vector<HistoryRecord>&, PairList&, NeighborStats&);
template void build_pair_list(const ParticleStore&, const Box&, const CellGrid&, double,
                              const std::vector<SpringRecord>&, PairList&, NeighborStats&);

HistoryRecord history_of(const PairList& list, const ParticleStore& s, size_t k) {
  const GlobalId gi = s.gid[list.lo[k]], gj = s.gid[list.hi[k]];
  HistoryRecord r;
  r.a = std::min(gi, gj);
  r.b = std::max(gi, gj);
  r.xi = gi < gj ? list.xi[k] : Vec3(-list.xi[k]);
  r.state = list.state[k];
  if (list.rolling) {
    r.xr = list.xr[k];
    r.xo = list.xo[k];
  }
  return r;
}

template <class R>
void extract_history(const PairList& list, const ParticleStore& s, std::vector<R>& out) {
  size_t touching = 0;  // (counted first: a growing vector would hold its old and new block together)
  for (size_t k = 0; k < list.size(); ++k) touching += (list.state[k] & kTouching) != 0;
  out.reserve(out.size() + touching);
  for (size_t k = 0; k < list.size(); ++k) {
    if (!(list.state[k] & kTouching)) continue;
    if constexpr (R::kRolling) {
      out.push_back(history_of(list, s, k));
    } else {
      const GlobalId gi = s.gid[list.lo[k]], gj = s.gid[list.hi[k]];
      out.push_back({std::min(gi, gj), std::max(gi, gj), gi < gj ? list.xi[k] : Vec3(-list.xi[k]), list.state[k]});
    }
  }
}
template void extract_history(const PairList&, const ParticleStore&, std::vector<HistoryRecord>&);
template void extract_history(const PairList&, const ParticleStore&, std::vector<SpringRecord>&);

}  // namespace pardem
