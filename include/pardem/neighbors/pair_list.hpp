#pragma once
// The Verlet pair list of one rank, with the contact history stored beside it.
//
// Order is what makes the trajectory independent of the rank count: pairs are sorted by
// (key[lo], key[hi]) with key[lo] < key[hi], and the force loop adds each pair to both particles
// in that order. Every particle therefore sums its contacts in increasing partner key, whatever
// the decomposition (keys are global: spatial code of the particle at the last rebuild, then its
// id). A rank lists every pair with at least one owned particle, so a pair across ranks is
// computed on both (identically) and no force is sent back.
#include <array>
#include <cstdint>
#include <vector>

#include "pardem/box/box.hpp"
#include "pardem/core/memory.hpp"
#include "pardem/particles/history_record.hpp"
#include "pardem/particles/particle_store.hpp"

namespace pardem {

struct PairList {
  std::vector<Index> lo, hi;        // particle indices, key[lo] < key[hi]
  std::vector<Vec3> xi;             // tangential spring, oriented lo -> hi
  std::vector<std::uint8_t> state;  // ContactState bits of the last evaluation
  // Rolling and torsion springs, only with rolling resistance (`rolling`; empty otherwise).
  bool rolling = false;
  std::vector<Vec3> xr;
  std::vector<double> xo;
  size_t size() const { return lo.size(); }
  size_t bytes() const {
    return bytes_of(lo) + bytes_of(hi) + bytes_of(xi) + bytes_of(state) + bytes_of(xr) + bytes_of(xo);
  }
  void clear() {
    lo.clear();
    hi.clear();
    xi.clear();
    state.clear();
    xr.clear();
    xo.clear();
  }
};

// Global cell grid: cells at least `cutoff` wide; each rank bins into the part of it that covers
// its region plus the halo (the whole axis, periodically, when that is everything).
struct CellGrid {
  std::array<int, 3> ncell{0, 0, 0};                  // global cells per axis
  std::array<int, 3> start{0, 0, 0};                  // first local cell (global index)
  std::array<int, 3> nlocal{0, 0, 0};                 // local cells per axis
  std::array<bool, 3> periodic{false, false, false};  // local range is the whole axis
  std::vector<Index> cell_begin;                      // CSR over local cells
  std::vector<Index> members;
  int local_cell(const FixedPos& p) const;  // -1 if outside the local range
  size_t bytes() const { return bytes_of(cell_begin) + bytes_of(members); }
};

struct NeighborStats {
  std::int64_t pairs = 0, candidates = 0, cells = 0;
};

// Spatial key of a particle: 10-bit Morton code of its fractional position, then its id.
std::uint64_t spatial_key(const FixedPos& p, GlobalId gid);

// Builds the cell grid for particles spread over this rank's region [begin, begin + width) per
// axis grown by `halo` (fractions of the box).
void build_cells(const ParticleStore& s, const Box& box, double cutoff, const std::array<double, 3>& begin,
                 const std::array<double, 3>& width, const std::array<double, 3>& halo, CellGrid& grid);

// All pairs with |d| < a_i + a_j + skin and at least one owned member, in canonical order, with
// their history looked up in `history` (sorted by sort_unique). R: HistoryRecord, or SpringRecord
// when the list has no rolling springs.
template <class R>
void build_pair_list(const ParticleStore& s, const Box& box, const CellGrid& grid, double skin,
                     const std::vector<R>& history, PairList& list, NeighborStats& stats);

// Entry k of the list as a record: canonical id pair a < b, spring oriented from a to b.
HistoryRecord history_of(const PairList& list, const ParticleStore& s, size_t k);

// The touching entries of the list as records (only pairs with at least one owned member exist).
template <class R>
void extract_history(const PairList& list, const ParticleStore& s, std::vector<R>& out);

}  // namespace pardem
