#pragma once
// The particles of a file read on many ranks, sorted by their file id across the ranks (a sample
// sort): each rank sorts its rows, regular samples of every rank (weighted by its count) give
// P - 1 splitters, and each row goes to the rank of its id's interval (MPI_Alltoallv). Equal ids
// land on one rank, so a repeated id is found there; the place of a row in increasing id order
// (the id the run gives it) is an exclusive scan of the counts plus its index. While rows travel
// a rank holds what it sends and what it receives: about twice its share. Private to io/.
#include <algorithm>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "pardem/core/types.hpp"
#include "pardem/io/particle_file.hpp"
#include "pardem/parallel/comm.hpp"

namespace pardem::io {

// A particle, or a velocity, and the line it is on: plain bytes, as they travel between ranks.
struct AtomRow {
  GlobalId id = 0;
  std::int64_t line = 0;
  double radius = 0, density = 0, x[3] = {}, v[3] = {}, w[3] = {};
};
struct VelocityRow {
  GlobalId id = 0;
  std::int64_t line = 0;
  double v[3] = {}, w[3] = {};
};

// The most rows a rank held at once (ParticleSet::held).
struct Held {
  std::int64_t now = 0, most = 0;
  void add(std::int64_t n) { most = std::max(most, now += n); }
  void drop(std::int64_t n) { now -= n; }
};

// Which rank holds which ids after the sort.
class IdSplit {
 public:
  // Collective; `rows` are this rank's, sorted by id.
  static IdSplit of(const Comm& comm, const std::vector<AtomRow>& rows);
  int rank_of(GlobalId id) const {
    return static_cast<int>(std::lower_bound(splitters_.begin(), splitters_.end(), id) - splitters_.begin());
  }

 private:
  std::vector<GlobalId> splitters_;  // P - 1, non-decreasing: rank k holds (s[k-1], s[k]]
};

template <class Row>
void sort_by_id(std::vector<Row>& rows) {
  std::sort(rows.begin(), rows.end(),
            [](const Row& a, const Row& b) { return a.id < b.id || (a.id == b.id && a.line < b.line); });
}
template <class Row>
void sort_by_line(std::vector<Row>& rows) {
  std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.line < b.line; });
}

// Collective MPI_Alltoallv of rows of `bytes` bytes each: send[r] rows (one block after another
// in `out`) to rank r; returns the rows received, rank by rank.
std::vector<int> exchange_counts(const Comm& comm, const std::vector<int>& send);
void exchange(const Comm& comm, const void* out, const std::vector<int>& send, void* in, const std::vector<int>& recv,
              std::size_t bytes);

// Collective: sends every row to the rank of its id; returns those received, sorted by id (then
// line). `rows` is emptied.
template <class Row>
std::vector<Row> route_by_id(const Comm& comm, const IdSplit& split, std::vector<Row>& rows, Held& held) {
  static_assert(std::is_trivially_copyable_v<Row>, "rows travel as bytes");
  sort_by_id(rows);
  if (comm.size() == 1) return std::move(rows);
  std::vector<int> send(static_cast<size_t>(comm.size()), 0);
  for (const Row& r : rows) ++send[static_cast<size_t>(split.rank_of(r.id))];  // (in rank order: sorted)
  const std::vector<int> recv = exchange_counts(comm, send);
  std::int64_t n = 0;
  for (int c : recv) n += c;
  std::vector<Row> in(static_cast<size_t>(n));
  held.add(n);
  exchange(comm, rows.data(), send, in.data(), recv, sizeof(Row));
  held.drop(static_cast<std::int64_t>(rows.size()));
  std::vector<Row>().swap(rows);
  sort_by_id(in);
  return in;
}

// After route_by_id: the first repetition in file order of an id among `rows` (sorted), its line
// and the line of the id's first appearance; false if no id appears twice.
struct Repeat {
  GlobalId id = 0;
  std::int64_t line = 0, first = 0;
};
bool first_repeat(const std::vector<AtomRow>& rows, Repeat& r);

// Collective: this rank's block of the id order (`rows`, as route_by_id leaves them) becomes the
// set's particles, in file order; sets set.first and set.held. `rows` is emptied.
ParticleSet block_of(const Comm& comm, std::vector<AtomRow>& rows, Held& held, ParticleSet& set);

}  // namespace pardem::io
