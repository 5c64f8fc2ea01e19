#include "parallel_read.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstring>

#include "pardem/core/log.hpp"

namespace pardem::io {

namespace {

// The first line start at or after `s` in (from, size): the byte after the first '\n' at or
// after s - 1. A line longer than LineReader::kMaxLine around s is an error of the rank that owns
// its start (a lower one), so the search stops after that many bytes and gives up (size): what
// this rank then reads does not matter.
std::int64_t line_start(int fd, const std::string& path, std::int64_t s, std::int64_t from, std::int64_t size) {
  if (s <= from) return from;
  if (s >= size) return size;
  std::vector<char> window(LineReader::kMaxLine + 2);
  const std::int64_t at = s - 1;
  const std::int64_t want = std::min<std::int64_t>(static_cast<std::int64_t>(window.size()), size - at);
  std::int64_t got = 0;
  while (got < want) {
    const ssize_t n = pread(fd, window.data() + got, static_cast<size_t>(want - got), static_cast<off_t>(at + got));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw Error(path + ": cannot read the particle file: " + std::strerror(errno), kExitCheckpoint);
    if (n == 0) break;  // (shorter than when it was opened: the readers fail on it)
    got += n;
  }
  const void* nl = std::memchr(window.data(), '\n', static_cast<size_t>(got));
  return nl ? at + (static_cast<const char*>(nl) - window.data()) + 1 : size;
}

}  // namespace

Range own_range(const Comm& comm, const std::string& path, std::int64_t from, std::int64_t size) {
  Range r;
  if (from >= size) {
    r.begin = r.end = size;
    return r;
  }
  std::string why;
  const int fd = open_input(path, why);
  if (fd < 0) throw Error(path + ": cannot open particle file" + (why.empty() ? "" : ": " + why), kExitCheckpoint);
  const std::int64_t n = size - from, p = comm.size(), k = comm.rank();
  try {
    r.begin = line_start(fd, path, from + n * k / p, from, size);
    r.end = std::max(r.begin, line_start(fd, path, from + n * (k + 1) / p, from, size));
  } catch (...) {
    close(fd);
    throw;
  }
  close(fd);
  return r;
}

std::int64_t number_lines(const Comm& comm, Range& range, std::int64_t before, std::int64_t mine) {
  range.lines_before = before + comm.exscan(mine);
  return before + comm.sum(mine);
}

void agree(const Comm& comm, std::int64_t key, const Error* mine) {
  struct {
    long key;
    int rank;
  } in{mine ? static_cast<long>(key) : LONG_MAX, comm.rank()}, out{};
  MPI_Allreduce(&in, &out, 1, MPI_LONG_INT, MPI_MINLOC, comm.raw());
  if (out.key == LONG_MAX) return;
  std::string what = mine ? mine->what() : "";
  int n[2] = {mine ? mine->status() : 0, static_cast<int>(what.size())};
  MPI_Bcast(n, 2, MPI_INT, out.rank, comm.raw());
  what.resize(static_cast<size_t>(n[1]));
  MPI_Bcast(what.data(), n[1], MPI_CHAR, out.rank, comm.raw());
  throw Error(what, n[0]);
}

void throw_earliest(const Comm& comm, std::int64_t line, const std::string& what) {
  const Error e(what, kExitCheckpoint);
  agree(comm, line, line > 0 ? &e : nullptr);
}

std::vector<char> allgather_bytes(const Comm& comm, const std::vector<char>& mine) {
  const int n = static_cast<int>(mine.size());
  std::vector<int> counts(static_cast<size_t>(comm.size())), displs(counts.size());
  MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm.raw());
  std::int64_t total = 0;
  for (size_t r = 0; r < counts.size(); ++r) {
    displs[r] = static_cast<int>(total);
    total += counts[r];
  }
  if (total > INT_MAX) throw Error("more than 2 GiB of section lines in a particle file", kExitCheckpoint);
  std::vector<char> all(static_cast<size_t>(total));
  MPI_Allgatherv(mine.data(), n, MPI_CHAR, all.data(), counts.data(), displs.data(), MPI_CHAR, comm.raw());
  return all;
}

}  // namespace pardem::io
