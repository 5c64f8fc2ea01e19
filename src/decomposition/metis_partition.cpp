// The METIS call and the renaming of its parts (on one rank; MetisDecomposition broadcasts).
#include <metis.h>

#include <algorithm>
#include <climits>
#include <tuple>

#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/decomposition/metis.hpp"

namespace pardem::metis {

static_assert(sizeof(idx_t) == sizeof(std::int32_t), "the cell graph is built with 32-bit METIS indices");

void cell_graph(const std::array<int, 3>& n, std::vector<std::int32_t>& xadj, std::vector<std::int32_t>& adjncy) {
  const int ncells = n[0] * n[1] * n[2];
  xadj.assign(1, 0);
  adjncy.clear();
  adjncy.reserve(static_cast<size_t>(ncells) * 26);
  auto wrap = [&](int c, int a) { return ((c % n[a]) + n[a]) % n[a]; };
  std::vector<std::int32_t> nb;
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        const int self = i + n[0] * (j + n[1] * k);
        nb.clear();
        for (int dz = -1; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const int c = wrap(i + dx, 0) + n[0] * (wrap(j + dy, 1) + n[1] * wrap(k + dz, 2));
              if (c != self) nb.push_back(c);
            }
        std::sort(nb.begin(), nb.end());
        nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
        adjncy.insert(adjncy.end(), nb.begin(), nb.end());
        xadj.push_back(static_cast<std::int32_t>(adjncy.size()));
      }
}

std::vector<int> partition(const std::array<int, 3>& cells, const std::vector<std::int64_t>& weight, int parts,
                           int seed) {
  const int ncells = cells[0] * cells[1] * cells[2];
  if (parts == 1) return std::vector<int>(static_cast<size_t>(ncells), 0);
  if (ncells < parts) {
    throw Error(
        format("decomposition: %d METIS cells (%d x %d x %d) for %d ranks: the box is too small for a graph "
               "partition on this many ranks",
               ncells, cells[0], cells[1], cells[2], parts));
  }
  std::vector<idx_t> xadj, adjncy;
  cell_graph(cells, xadj, adjncy);
  // Vertex weights are 32-bit: scale the measured work down if it would overflow a sum.
  std::int64_t total = 0;
  for (std::int64_t w : weight) total += w;
  const std::int64_t scale = 1 + total / (INT_MAX / 4);
  std::vector<idx_t> vwgt(weight.size());
  for (size_t c = 0; c < weight.size(); ++c) vwgt[c] = static_cast<idx_t>(std::max<std::int64_t>(1, weight[c] / scale));
  idx_t options[METIS_NOPTIONS];
  METIS_SetDefaultOptions(options);
  options[METIS_OPTION_CONTIG] = 1;  // one connected region per rank
  options[METIS_OPTION_SEED] = seed;
  options[METIS_OPTION_NUMBERING] = 0;
  idx_t nvtxs = ncells, ncon = 1, nparts = parts, objval = 0;
  std::vector<idx_t> part(static_cast<size_t>(ncells), 0);
  const int status = METIS_PartGraphKway(&nvtxs, &ncon, xadj.data(), adjncy.data(), vwgt.data(), nullptr, nullptr,
                                         &nparts, nullptr, nullptr, options, &objval, part.data());
  if (status != METIS_OK) throw Error(format("decomposition: METIS_PartGraphKway failed (status %d)", status));
  return std::vector<int>(part.begin(), part.end());
}

std::vector<int> renumber(const std::vector<int>& fresh, const std::vector<int>& old,
                          const std::vector<std::int64_t>& particles, int parts) {
  const size_t P = static_cast<size_t>(parts);
  std::vector<std::int64_t> overlap(P * P, 0);  // [fresh part][old owner]
  for (size_t c = 0; c < fresh.size(); ++c)
    overlap[static_cast<size_t>(fresh[c]) * P + static_cast<size_t>(old[c])] += particles[c];
  std::vector<std::tuple<std::int64_t, int, int>> order;  // (-overlap, fresh, old): largest first, ties by index
  for (size_t f = 0; f < P; ++f)
    for (size_t o = 0; o < P; ++o) order.emplace_back(-overlap[f * P + o], static_cast<int>(f), static_cast<int>(o));
  std::sort(order.begin(), order.end());
  std::vector<int> name(P, -1);
  std::vector<bool> taken(P, false);
  for (const auto& [neg, f, o] : order) {
    if (name[static_cast<size_t>(f)] >= 0 || taken[static_cast<size_t>(o)]) continue;
    name[static_cast<size_t>(f)] = o;
    taken[static_cast<size_t>(o)] = true;
  }
  std::vector<int> out(fresh.size());
  for (size_t c = 0; c < fresh.size(); ++c) out[c] = name[static_cast<size_t>(fresh[c])];
  return out;
}

}  // namespace pardem::metis
