#pragma once
// Moving plain rows between ranks: to a rank chosen per row, or to the rank holding the row's
// block of ids (then sorted by id), as checkpoints and snapshots need.
#include <functional>
#include <stdexcept>
#include <utility>
#include <vector>

#include "pardem/parallel/blocks.hpp"
#include "pardem/parallel/comm.hpp"

namespace pardem {

// Every row to dest(row); returns the rows that came here (in source-rank order, and in the
// order of `rows` from each source). The rows are grouped by destination in one buffer (none at
// all when they already are, as on one rank) and received straight into the result: a
// checkpoint's temporaries are what sets the peak memory of a run.
template <class T, class Dest>
std::vector<T> send_rows(const Comm& comm, const std::vector<T>& rows, Dest dest, std::vector<T>* consumed = nullptr) {
  const size_t p = static_cast<size_t>(comm.size());
  std::vector<int> to(rows.size());
  std::vector<size_t> count(p, 0);
  bool grouped = true;
  for (size_t k = 0; k < rows.size(); ++k) {
    to[k] = dest(rows[k]);
    if (to[k] < 0 || static_cast<size_t>(to[k]) >= p) throw std::runtime_error("a row has no destination rank");
    grouped = grouped && (k == 0 || to[k] >= to[k - 1]);
    ++count[static_cast<size_t>(to[k])];
  }
  std::vector<T> packed;
  if (!grouped) {
    std::vector<size_t> at(p, 0);
    for (size_t r = 1; r < p; ++r) at[r] = at[r - 1] + count[r - 1];
    packed.resize(rows.size());
    for (size_t k = 0; k < rows.size(); ++k) packed[at[static_cast<size_t>(to[k])]++] = rows[k];
  }
  std::vector<int>().swap(to);
  // The caller's rows, when it gives them up, are freed once they are grouped (not held beside
  // the buffer and the result).
  if (consumed && !grouped) std::vector<T>().swap(*consumed);
  std::vector<std::int64_t> send_bytes(p);
  for (size_t r = 0; r < p; ++r) send_bytes[r] = static_cast<std::int64_t>(count[r] * sizeof(T));
  const std::vector<std::int64_t> recv_bytes = comm.alltoall_counts(send_bytes);
  std::int64_t total = 0;
  for (std::int64_t b : recv_bytes) total += b;
  std::vector<T> got(static_cast<size_t>(total) / sizeof(T));
  comm.alltoallv_bytes(grouped ? static_cast<const void*>(rows.data()) : packed.data(), send_bytes, got.data(),
                       recv_bytes);
  return got;
}
// The same, for rows the caller gives up (moved in): they are freed as soon as they are grouped.
template <class T, class Dest>
std::vector<T> send_rows(const Comm& comm, std::vector<T>&& rows, Dest dest) {
  std::vector<T> mine = std::move(rows);
  std::vector<T> got = send_rows(comm, mine, dest, &mine);
  std::vector<T>().swap(mine);
  return got;
}

// Rows that should hold exactly the ids [begin, begin + size) into id order in place (a cycle per
// misplaced row), not into a second copy. False if they do not.
template <class T>
bool place_by_id(std::vector<T>& got, std::int64_t begin) {
  for (size_t k = 0; k < got.size(); ++k) {
    while (true) {
      const std::int64_t slot = static_cast<std::int64_t>(got[k].id) - begin;
      if (slot < 0 || slot >= static_cast<std::int64_t>(got.size())) return false;
      if (static_cast<size_t>(slot) == k) break;
      if (got[static_cast<size_t>(slot)].id == got[k].id) return false;
      std::swap(got[k], got[static_cast<size_t>(slot)]);
    }
  }
  return true;
}

// This rank's block [begin, end) of rows with ids 0..n-1, received, into id order in place.
template <class T>
std::vector<T> in_id_order(const Comm& comm, std::vector<T> got, std::int64_t n) {
  const int p = comm.size();
  const std::int64_t begin = block_begin(n, p, comm.rank());
  if (static_cast<std::int64_t>(got.size()) != block_begin(n, p, comm.rank() + 1) - begin || !place_by_id(got, begin))
    throw std::runtime_error("rows are not the ids 0..N-1");
  return got;
}

// Rows with ids 0..n-1 spread anyhow over the ranks -> this rank's block [begin, end), in id order.
template <class T>
std::vector<T> rows_to_id_blocks(const Comm& comm, const std::vector<T>& rows, std::int64_t n) {
  const int p = comm.size();
  return in_id_order(comm, send_rows(comm, rows, [&](const T& r) { return block_of(r.id, n, p); }), n);
}
// The same for rows the caller gives up (moved in): freed once grouped for sending.
template <class T>
std::vector<T> rows_to_id_blocks(const Comm& comm, std::vector<T>&& rows, std::int64_t n) {
  const int p = comm.size();
  return in_id_order(comm, send_rows(comm, std::move(rows), [&](const T& r) { return block_of(r.id, n, p); }), n);
}

}  // namespace pardem
