#include "pardem/particles/history_record.hpp"

#include <algorithm>
#include <array>
#include <cstddef>

namespace pardem {

namespace {

// The records' (a, b) as one 64-bit key, with each record's place: sorted by an LSD radix sort
// (4 passes of 16 bits, stable; a pass whose digit is the same for every record is skipped: the
// high digits of ids below 65536), then the records gathered in that order. The pair (a, b) is
// unique but for identical duplicates, so the order is the one std::sort with history_less gives.
// Measured at a rebuild of the N = 9261 bench job (~40000 records): 2.6 -> ~1 ms per sort
// (docs/performance.md, issue 15).
void radix_sort(std::vector<HistoryRecord>& r) {
  const size_t n = r.size();
  struct Item {
    std::uint64_t key;
    std::size_t at;
  };
  std::vector<Item> x(n), y(n);
  for (size_t q = 0; q < n; ++q) x[q] = {static_cast<std::uint64_t>(r[q].a) << 32 | r[q].b, q};
  for (int pass = 0; pass < 4; ++pass) {
    const int shift = 16 * pass;
    std::vector<std::size_t> start(65537, 0);
    for (const Item& it : x) ++start[(it.key >> shift & 0xFFFF) + 1];
    if (std::find(start.begin() + 1, start.end(), n) != start.end()) continue;  // one digit: stays in order
    for (size_t d = 1; d < start.size(); ++d) start[d] += start[d - 1];
    for (const Item& it : x) y[start[it.key >> shift & 0xFFFF]++] = it;
    x.swap(y);
  }
  std::vector<HistoryRecord> sorted(n);
  for (size_t q = 0; q < n; ++q) sorted[q] = r[x[q].at];
  r.swap(sorted);
}

}  // namespace

void sort_unique(std::vector<HistoryRecord>& r) {
  if (r.size() < 4096)
    std::sort(r.begin(), r.end(), history_less);
  else
    radix_sort(r);
  r.erase(std::unique(r.begin(), r.end(),
                      [](const HistoryRecord& x, const HistoryRecord& y) { return x.a == y.a && x.b == y.b; }),
          r.end());
}

}  // namespace pardem
