#pragma once
// A graph partition of the global cell grid (METIS). The cells are fixed in fractional
// coordinates (they follow the deforming box) and are at least the ghost layer wide in the
// smallest box of the run, so a particle's ghosts go only to the owners of its cell's 26
// periodic neighbours, and a particle moves at most into a neighbouring cell between rebuilds.
// Every rank holds the same cell -> rank table (computed on rank 0 and broadcast).
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "pardem/decomposition/decomposition.hpp"

namespace pardem {

class MetisDecomposition : public Decomposition {
 public:
  // `owner_of_cell`: cells x fastest, values in [0, size); the same table on every rank.
  MetisDecomposition(int rank, int size, const std::array<int, 3>& cells, std::vector<int> owner_of_cell, int seed);

  // Cells per axis: floor(smallest_box / w), at least 1, with w = layer (the widest ghost layer)
  // or wider, so that there are at most about 512 cells per part.
  static std::array<int, 3> choose_cells(const Vec3& smallest_box, double layer, int parts);
  // Collective: a partition of cells of weight 1 each (start-up: no particle is known yet).
  static std::unique_ptr<MetisDecomposition> uniform(const Comm& comm, const std::array<int, 3>& cells, int seed);

  int rank() const override { return rank_; }
  int size() const override { return size_; }
  int owner(const FixedPos& p) const override { return table_[static_cast<size_t>(cell_of(p))]; }
  void halo_ranks(const FixedPos& p, const std::array<double, 3>& halo, std::vector<int>& out) const override;
  const std::vector<int>& neighbor_ranks() const override { return neighbors_; }
  void extent(int axis, double& begin, double& width) const override;
  void check_halo(const std::array<double, 3>& halo) const override;
  std::string describe() const override;
  std::unique_ptr<Decomposition> rebalanced(const Comm& comm, const FixedPos* pos, const std::int64_t* work,
                                            Index n) const override;

  int cell_of(const FixedPos& p) const;
  const std::array<int, 3>& cells() const { return cells_; }
  const std::vector<int>& table() const { return table_; }

 private:
  int wrap(int i, int j, int k) const;
  std::array<int, 3> cells_;
  std::vector<int> table_;
  int rank_, size_, seed_;
  std::vector<int> neighbors_;
  std::array<double, 3> begin_{0, 0, 0}, width_{0, 0, 0};
};

// The partitioner itself (src/decomposition/metis_partition.cpp), on one rank.
namespace metis {

// The periodic cell grid as a graph with its 26 neighbours (CSR, duplicates removed when an axis
// has fewer than three cells).
void cell_graph(const std::array<int, 3>& cells, std::vector<std::int32_t>& xadj, std::vector<std::int32_t>& adjncy);

// METIS_PartGraphKway of the cell graph into `parts` contiguous parts of about equal weight, with
// a fixed seed. Throws Error if METIS fails.
std::vector<int> partition(const std::array<int, 3>& cells, const std::vector<std::int64_t>& weight, int parts,
                           int seed);

// Renames the parts of `fresh` so that they overlap `old` (both cell -> part tables) as much as
// possible, counted in `particles` per cell: greedy matching, largest overlap first (SWIFT).
std::vector<int> renumber(const std::vector<int>& fresh, const std::vector<int>& old,
                          const std::vector<std::int64_t>& particles, int parts);

}  // namespace metis

}  // namespace pardem
