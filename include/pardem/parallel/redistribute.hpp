#pragma once
// Moving plain rows between ranks: to a rank chosen per row, or to the rank holding the row's
// block of ids (then sorted by id), as checkpoints and snapshots need.
#include <cstring>
#include <functional>
#include <stdexcept>
#include <vector>

#include "pardem/parallel/blocks.hpp"
#include "pardem/parallel/comm.hpp"

namespace pardem {

// Every row to dest(row); returns the rows that came here (in source-rank order).
template <class T, class Dest>
std::vector<T> send_rows(const Comm& comm, const std::vector<T>& rows, Dest dest) {
  std::vector<std::vector<char>> out(static_cast<size_t>(comm.size()));
  for (const T& r : rows) {
    const char* c = reinterpret_cast<const char*>(&r);
    auto& b = out[static_cast<size_t>(dest(r))];
    b.insert(b.end(), c, c + sizeof(T));
  }
  const std::vector<char> in = comm.alltoall_bytes(out);
  std::vector<T> got(in.size() / sizeof(T));
  if (!got.empty()) std::memcpy(static_cast<void*>(got.data()), in.data(), got.size() * sizeof(T));
  return got;
}

// Rows with ids 0..n-1 spread anyhow over the ranks -> this rank's block [begin, end), in id order.
template <class T>
std::vector<T> rows_to_id_blocks(const Comm& comm, const std::vector<T>& rows, std::int64_t n) {
  const int p = comm.size();
  std::vector<T> got = send_rows(comm, rows, [&](const T& r) { return block_of(r.id, n, p); });
  const std::int64_t begin = block_begin(n, p, comm.rank());
  if (static_cast<std::int64_t>(got.size()) != block_begin(n, p, comm.rank() + 1) - begin)
    throw std::runtime_error("rows are not the ids 0..N-1");
  std::vector<T> sorted(got.size());
  for (const T& r : got) sorted[static_cast<size_t>(r.id - begin)] = r;
  return sorted;
}

}  // namespace pardem
