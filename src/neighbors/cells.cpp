#include <cmath>

#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/neighbors/pair_list.hpp"

namespace pardem {

namespace {
// Spreads the low 10 bits of x to every third bit.
std::uint64_t spread3(std::uint64_t x) {
  x &= 0x3ff;
  x = (x | (x << 16)) & 0x30000ff;
  x = (x | (x << 8)) & 0x300f00f;
  x = (x | (x << 4)) & 0x30c30c3;
  x = (x | (x << 2)) & 0x9249249;
  return x;
}
}  // namespace

std::uint64_t spatial_key(const FixedPos& p, GlobalId gid) {
  const std::uint64_t m = spread3(p.c[0] >> 54) | (spread3(p.c[1] >> 54) << 1) | (spread3(p.c[2] >> 54) << 2);
  return (m << 32) | gid;
}

int CellGrid::local_cell(const FixedPos& p) const {
  int l[3];
  for (int a = 0; a < 3; ++a) {
    const int c = static_cast<int>(fixed_slab(p.c[a], static_cast<unsigned>(ncell[a])));
    l[a] = ((c - start[a]) % ncell[a] + ncell[a]) % ncell[a];
    if (l[a] >= nlocal[a]) return -1;
  }
  return l[0] + nlocal[0] * (l[1] + nlocal[1] * l[2]);
}

void build_cells(const ParticleStore& s, const Box& box, double cutoff, const std::array<double, 3>& begin,
                 const std::array<double, 3>& width, const std::array<double, 3>& halo, CellGrid& g) {
  for (int a = 0; a < 3; ++a) {
    const int n = static_cast<int>(std::floor(box.length(a) / cutoff));
    if (n < 3) {
      throw Error(
          format("box length along %c (%.6g) is less than three neighbor cutoffs "
                 "(3 x %.6g): the periodic box is too small for these particles",
                 "xyz"[a], box.length(a), cutoff));
    }
    g.ncell[a] = n;
    const double lo = begin[a] - halo[a], hi = begin[a] + width[a] + halo[a];
    const int first = static_cast<int>(std::floor(lo * n)) - 1;  // one spare cell each side
    const int last = static_cast<int>(std::ceil(hi * n)) + 1;
    if (last - first >= n) {
      g.periodic[a] = true;
      g.start[a] = 0;
      g.nlocal[a] = n;
    } else {
      g.periodic[a] = false;
      g.start[a] = ((first % n) + n) % n;
      g.nlocal[a] = last - first;
    }
  }
  const int ncells = g.nlocal[0] * g.nlocal[1] * g.nlocal[2];
  g.cell_begin.assign(static_cast<size_t>(ncells) + 1, 0);
  const Index n = s.size();
  std::vector<int> cell_of(static_cast<size_t>(n));
  for (Index i = 0; i < n; ++i) {
    const int c = g.local_cell(s.pos[i]);
    if (c < 0) {
      const Vec3 x = box.position(s.pos[i]);
      throw Error(
          format("internal: particle %u at (%.6g, %.6g, %.6g) lies outside this rank's "
                 "cell range",
                 s.gid[i], x[0], x[1], x[2]));
    }
    cell_of[i] = c;
    ++g.cell_begin[c + 1];
  }
  for (int c = 0; c < ncells; ++c) g.cell_begin[c + 1] += g.cell_begin[c];
  g.members.resize(static_cast<size_t>(n));
  std::vector<Index> fill(g.cell_begin.begin(), g.cell_begin.end() - 1);
  for (Index i = 0; i < n; ++i) g.members[fill[cell_of[i]]++] = i;
}

}  // namespace pardem
