#pragma once
// Reading a text file on all ranks at once, each its own byte range (the particle readers of
// particle_file.cpp and lammps_read.cpp). Rank r of P takes the lines that START in
// [from + (size - from) r / P, from + (size - from) (r + 1) / P) of the part after `from` (what
// precedes, a header, every rank streams itself); a first pass counts the lines of each range
// and an exclusive scan of the counts numbers them, so that messages name the same line as a
// reader going through the file alone. Errors are agreed on: every rank throws the same. Private
// to io/.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "pardem/core/error.hpp"
#include "pardem/io/input_file.hpp"
#include "pardem/parallel/comm.hpp"

namespace pardem::io {

struct Range {
  std::int64_t begin = 0, end = 0;  // bytes: [begin, end) holds the first bytes of this rank's lines
  std::int64_t lines_before = 0;    // lines of the file before `begin` (after number_lines)
};

// This rank's range of [from, size) (collective only in that every rank computes its own; reads
// at most two short windows of the file to find line starts).
Range own_range(const Comm& comm, const std::string& path, std::int64_t from, std::int64_t size);

// f(number, text) for each line of the range, read through a LineReader (bounded lines, no
// control bytes) numbered from range.lines_before + 1.
template <class F>
void each_line(const std::string& path, const char* what, const Range& range, F f) {
  if (range.begin >= range.end) return;
  LineReader in(path, what, range.begin, range.lines_before);
  for (std::string text; in.offset() < range.end && in.next(text);) f(in.number(), text);
}

// Collective: sets range.lines_before = `before` (the lines before `from`) + the lines of the
// lower ranks (`mine`: this rank's count); returns the lines of the whole file.
std::int64_t number_lines(const Comm& comm, Range& range, std::int64_t before, std::int64_t mine);

// Collective: if any rank has an Error, every rank throws the one with the smallest key (ties:
// the lowest rank's). Keys: a rank for line-by-line errors (the lowest failing rank holds the
// first bad line), a line for whole-file checks (the earliest offending line).
void agree(const Comm& comm, std::int64_t key, const Error* mine);
inline void agree(const Comm& comm, const Error* mine) { agree(comm, comm.rank(), mine); }
// Collective: the earliest of the ranks' failures by line; line <= 0: none on this rank.
void throw_earliest(const Comm& comm, std::int64_t line, const std::string& what);

// Runs f() on every rank; an Error on any rank is thrown on all (the lowest rank's).
template <class F>
void together(const Comm& comm, F f) {
  std::unique_ptr<Error> failed;
  try {
    f();
  } catch (const Error& e) {
    failed = std::make_unique<Error>(e);
  }
  agree(comm, failed.get());
}

// Collective: every rank's bytes, concatenated in rank order.
std::vector<char> allgather_bytes(const Comm& comm, const std::vector<char>& mine);

}  // namespace pardem::io
