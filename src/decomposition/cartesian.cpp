#include <algorithm>
#include <limits>

#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/decomposition/decomposition.hpp"

namespace pardem {

CartesianDecomposition::CartesianDecomposition(int rank, const std::array<int, 3>& dims) : dims_(dims), rank_(rank) {
  // Rank order: x fastest.
  coord_ = {rank % dims_[0], (rank / dims_[0]) % dims_[1], rank / (dims_[0] * dims_[1])};
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int r = rank_of({coord_[0] + dx, coord_[1] + dy, coord_[2] + dz});
        if (r != rank_) neighbors_.push_back(r);
      }
  std::sort(neighbors_.begin(), neighbors_.end());
  neighbors_.erase(std::unique(neighbors_.begin(), neighbors_.end()), neighbors_.end());
}

int CartesianDecomposition::rank_of(const std::array<int, 3>& c) const {
  int w[3];
  for (int a = 0; a < 3; ++a) w[a] = ((c[a] % dims_[a]) + dims_[a]) % dims_[a];
  return w[0] + dims_[0] * (w[1] + dims_[1] * w[2]);
}

int CartesianDecomposition::owner(const FixedPos& p) const {
  return rank_of({static_cast<int>(fixed_slab(p.c[0], dims_[0])), static_cast<int>(fixed_slab(p.c[1], dims_[1])),
                  static_cast<int>(fixed_slab(p.c[2], dims_[2]))});
}

void CartesianDecomposition::halo_ranks(const FixedPos& p, const std::array<double, 3>& halo,
                                        std::vector<int>& out) const {
  // Per axis, the slabs whose grown region holds p: its own, and the next one down or up when p
  // is within the halo of that boundary.
  int cand[3][3];
  int ncand[3];
  for (int a = 0; a < 3; ++a) {
    const unsigned n = static_cast<unsigned>(dims_[a]);
    const int c = static_cast<int>(fixed_slab(p.c[a], n));
    ncand[a] = 0;
    cand[a][ncand[a]++] = c;
    if (n == 1) continue;
    const double from_lo = fixed_to_frac(p.c[a] - fixed_slab_begin(c, n));
    const double from_hi = 1.0 / n - from_lo;
    if (from_lo < halo[a]) cand[a][ncand[a]++] = c - 1;
    if (from_hi <= halo[a]) cand[a][ncand[a]++] = c + 1;
  }
  const size_t first = out.size();
  const int self = rank_;  // (not owner(p): a minimiser keeps particles that left the region)
  for (int i = 0; i < ncand[0]; ++i)
    for (int j = 0; j < ncand[1]; ++j)
      for (int k = 0; k < ncand[2]; ++k) {
        const int r = rank_of({cand[0][i], cand[1][j], cand[2][k]});
        if (r == self) continue;
        if (std::find(out.begin() + first, out.end(), r) == out.end()) out.push_back(r);
      }
}

void CartesianDecomposition::extent(int axis, double& begin, double& width) const {
  begin = static_cast<double>(coord_[axis]) / dims_[axis];
  width = 1.0 / dims_[axis];
}

void CartesianDecomposition::check_halo(const std::array<double, 3>& halo) const {
  for (int a = 0; a < 3; ++a) {
    if (dims_[a] > 1 && 1.0 / dims_[a] < halo[a]) {
      throw Error(
          format("decomposition: %d ranks along axis %c make regions %.4g box lengths wide, "
                 "narrower than the ghost layer (%.4g box lengths); use fewer ranks along "
                 "that axis (decomposition.grid) or a larger box",
                 dims_[a], "xyz"[a], 1.0 / dims_[a], halo[a]));
    }
  }
}

std::string CartesianDecomposition::describe() const {
  return format("cartesian %d x %d x %d", dims_[0], dims_[1], dims_[2]);
}

std::array<int, 3> CartesianDecomposition::choose_dims(int n, const Vec3& Lmin, double halo) {
  std::array<int, 3> best{0, 0, 0};
  double best_cost = std::numeric_limits<double>::infinity();
  // Descending loops: among grids of equal halo volume the first found cuts x most, then y
  // (slabs before pencils: fewer neighbor ranks).
  for (int px = n; px >= 1; --px) {
    if (n % px) continue;
    for (int py = n / px; py >= 1; --py) {
      if ((n / px) % py) continue;
      const int pz = n / px / py;
      const std::array<int, 3> p{px, py, pz};
      bool fits = true;
      double cost = 0.0;  // halo volume: two layers per cut axis, each a face of the box
      for (int a = 0; a < 3; ++a) {
        if (p[a] == 1) continue;
        if (Lmin[a] / p[a] < halo) fits = false;
        cost += 2.0 * p[a] * halo * (Lmin[0] * Lmin[1] * Lmin[2] / Lmin[a]);
      }
      // Strictly better only: ties keep the earlier grid.
      if (fits && cost < best_cost * (1.0 - 1e-12)) {
        best_cost = cost;
        best = p;
      }
    }
  }
  if (best[0] == 0) {
    throw Error(
        format("decomposition: no grid of %d ranks keeps every region at least %.4g wide "
               "(smallest box %.4g x %.4g x %.4g); run on fewer ranks",
               n, halo, Lmin[0], Lmin[1], Lmin[2]));
  }
  return best;
}

}  // namespace pardem
