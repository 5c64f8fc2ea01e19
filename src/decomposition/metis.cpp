#include "pardem/decomposition/metis.hpp"

#include <algorithm>
#include <cmath>

#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"

namespace pardem {

namespace {

// The same table on every rank: computed on rank 0, broadcast.
std::vector<int> broadcast_table(const Comm& comm, std::vector<int> table, size_t ncells) {
  table.resize(ncells);
  MPI_Bcast(table.data(), static_cast<int>(ncells), MPI_INT, 0, comm.raw());
  return table;
}

// The smallest cyclic interval of slabs (of n) that holds every marked slab: [begin, begin + width).
void bounding_interval(const std::vector<bool>& marked, double& begin, double& width) {
  const int n = static_cast<int>(marked.size());
  int count = 0;
  for (bool m : marked) count += m;
  if (count == 0 || count == n) {
    begin = 0.0;
    width = count == 0 ? 0.0 : 1.0;
    return;
  }
  // The longest cyclic run of unmarked slabs is left out.
  int best_len = 0, best_end = 0;
  for (int s = 0; s < n; ++s) {
    if (marked[s] || !marked[(s + n - 1) % n]) continue;  // s starts a gap
    int len = 0;
    while (!marked[(s + len) % n]) ++len;
    if (len > best_len) best_len = len, best_end = (s + len) % n;
  }
  begin = static_cast<double>(best_end) / n;
  width = static_cast<double>(n - best_len) / n;
}

}  // namespace

MetisDecomposition::MetisDecomposition(int rank, int size, const std::array<int, 3>& cells,
                                       std::vector<int> owner_of_cell, int seed)
    : cells_(cells), table_(std::move(owner_of_cell)), rank_(rank), size_(size), seed_(seed) {
  const auto [nx, ny, nz] = cells_;
  if (table_.size() != static_cast<size_t>(nx) * ny * nz) throw Error("internal: METIS table of the wrong size");
  std::array<std::vector<bool>, 3> marked{std::vector<bool>(nx), std::vector<bool>(ny), std::vector<bool>(nz)};
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        if (table_[static_cast<size_t>(wrap(i, j, k))] != rank_) continue;
        marked[0][i] = marked[1][j] = marked[2][k] = true;
        for (int dz = -1; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const int r = table_[static_cast<size_t>(wrap(i + dx, j + dy, k + dz))];
              if (r != rank_) neighbors_.push_back(r);
            }
      }
  std::sort(neighbors_.begin(), neighbors_.end());
  neighbors_.erase(std::unique(neighbors_.begin(), neighbors_.end()), neighbors_.end());
  for (int a = 0; a < 3; ++a) bounding_interval(marked[a], begin_[a], width_[a]);
}

int MetisDecomposition::wrap(int i, int j, int k) const {
  const int c[3] = {i, j, k};
  int w[3];
  for (int a = 0; a < 3; ++a) w[a] = ((c[a] % cells_[a]) + cells_[a]) % cells_[a];
  return w[0] + cells_[0] * (w[1] + cells_[1] * w[2]);
}

int MetisDecomposition::cell_of(const FixedPos& p) const {
  int c[3];
  for (int a = 0; a < 3; ++a) c[a] = static_cast<int>(fixed_slab(p.c[a], static_cast<unsigned>(cells_[a])));
  return c[0] + cells_[0] * (c[1] + cells_[1] * c[2]);
}

std::array<int, 3> MetisDecomposition::choose_cells(const Vec3& smallest_box, double layer, int parts) {
  // Cells as narrow as the layer allows, unless that makes more than kCellsPerPart per rank: a
  // finer graph balances no better than ~1 / kCellsPerPart and costs METIS, the table and the
  // broadcast more (50000 particles at volume fraction 0.12 would be 46^3 cells).
  constexpr double kCellsPerPart = 512;
  double width = layer;
  const double volume = smallest_box[0] * smallest_box[1] * smallest_box[2];
  width = std::max(width, std::cbrt(volume / (kCellsPerPart * parts)));
  std::array<int, 3> n{1, 1, 1};
  for (int a = 0; a < 3; ++a) n[a] = std::max(1, static_cast<int>(std::floor(smallest_box[a] / width)));
  return n;
}

std::unique_ptr<MetisDecomposition> MetisDecomposition::uniform(const Comm& comm, const std::array<int, 3>& cells,
                                                                int seed) {
  const size_t ncells = static_cast<size_t>(cells[0]) * cells[1] * cells[2];
  std::vector<int> table;
  if (comm.root()) table = metis::partition(cells, std::vector<std::int64_t>(ncells, 1), comm.size(), seed);
  return std::make_unique<MetisDecomposition>(comm.rank(), comm.size(), cells,
                                              broadcast_table(comm, std::move(table), ncells), seed);
}

void MetisDecomposition::halo_ranks(const FixedPos& p, const std::array<double, 3>& halo, std::vector<int>& out) const {
  // Per axis, the cells whose grown region holds p: its own, and the next one down or up when p
  // is within the halo of that boundary (the same tests as the grid's slabs).
  int cand[3][3];
  int ncand[3];
  for (int a = 0; a < 3; ++a) {
    const unsigned n = static_cast<unsigned>(cells_[a]);
    const int c = static_cast<int>(fixed_slab(p.c[a], n));
    ncand[a] = 0;
    cand[a][ncand[a]++] = c;
    if (n == 1) continue;
    const double from_lo = fixed_to_frac(p.c[a] - fixed_slab_begin(static_cast<unsigned>(c), n));
    const double from_hi = 1.0 / n - from_lo;
    if (from_lo < halo[a]) cand[a][ncand[a]++] = c - 1;
    if (from_hi <= halo[a]) cand[a][ncand[a]++] = c + 1;
  }
  const size_t first = out.size();
  for (int i = 0; i < ncand[0]; ++i)
    for (int j = 0; j < ncand[1]; ++j)
      for (int k = 0; k < ncand[2]; ++k) {
        const int r = table_[static_cast<size_t>(wrap(cand[0][i], cand[1][j], cand[2][k]))];
        if (r == rank_) continue;  // (not owner(p): a minimiser keeps particles that left the region)
        if (std::find(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(), r) == out.end()) out.push_back(r);
      }
}

void MetisDecomposition::extent(int axis, double& begin, double& width) const {
  begin = begin_[axis];
  width = width_[axis];
}

void MetisDecomposition::check_halo(const std::array<double, 3>& halo) const {
  for (int a = 0; a < 3; ++a) {
    if (cells_[a] > 1 && 1.0 / cells_[a] < halo[a]) {
      throw Error(
          format("decomposition: the METIS cells along %c are %.4g box lengths wide, narrower than the "
                 "ghost layer (%.4g box lengths); the cells were sized for a smaller layer",
                 "xyz"[a], 1.0 / cells_[a], halo[a]));
    }
  }
}

std::string MetisDecomposition::describe() const {
  std::vector<int> cells_per_rank(static_cast<size_t>(size_), 0);
  for (int r : table_) ++cells_per_rank[static_cast<size_t>(r)];
  const auto [lo, hi] = std::minmax_element(cells_per_rank.begin(), cells_per_rank.end());
  return format("metis %d parts of %d x %d x %d cells (%d to %d cells per rank)", size_, cells_[0], cells_[1],
                cells_[2], *lo, *hi);
}

// Weights per cell: the measured work of its particles (their pair-list entries), summed over all
// ranks, plus 1 per cell; a new partition on rank 0, renamed onto the present owners, broadcast.
// The weight is the quantity the imbalance is measured in (Engine::work): with 1 per particle on
// top, a rank of dilute gas (many particles, few pairs) and one of a dense cluster were "balanced"
// with unequal pair lists, the threshold was never met again and every rebuild rebalanced
// (tools/bench/jobs/ball-gas.toml: 440 rebalances in 747 rebuilds, against 5).
std::unique_ptr<Decomposition> MetisDecomposition::rebalanced(const Comm& comm, const FixedPos* pos,
                                                              const std::int64_t* work, Index n) const {
  const size_t ncells = table_.size();
  std::vector<std::int64_t> acc(2 * ncells, 0);  // weight per cell, then particles per cell
  for (Index i = 0; i < n; ++i) {
    const size_t c = static_cast<size_t>(cell_of(pos[i]));
    acc[c] += work[i];
    acc[ncells + c] += 1;
  }
  comm.sum_inplace(acc);
  std::vector<int> table;
  if (comm.root()) {
    std::vector<std::int64_t> weight(acc.begin(), acc.begin() + static_cast<std::ptrdiff_t>(ncells));
    const std::vector<std::int64_t> particles(acc.begin() + static_cast<std::ptrdiff_t>(ncells), acc.end());
    for (auto& w : weight) w += 1;  // an empty (or pair-free) cell still costs its loop
    table = metis::renumber(metis::partition(cells_, weight, size_, seed_), table_, particles, size_);
  }
  return std::make_unique<MetisDecomposition>(rank_, size_, cells_, broadcast_table(comm, std::move(table), ncells),
                                              seed_);
}

}  // namespace pardem
