#include "pardem/particles/history_record.hpp"

#include <algorithm>
#include <cstddef>

#include "pardem/core/radix_sort.hpp"

namespace pardem {

namespace {

// The records' (a, b) as one 64-bit key, with each record's place, sorted by core/radix_sort.hpp,
// then the records gathered in that order. The pair (a, b) is unique but for identical
// duplicates, so the order is the one std::sort with history_less gives. Measured at a rebuild of
// the N = 9261 bench job (~40000 records): 2.6 -> ~1 ms per sort (docs/performance.md, issue 15).
void radix_sort_records(std::vector<HistoryRecord>& r) {
  const size_t n = r.size();
  struct Item {
    std::uint64_t key;
    std::size_t at;
  };
  std::vector<Item> x(n);
  for (size_t q = 0; q < n; ++q) x[q] = {static_cast<std::uint64_t>(r[q].a) << 32 | r[q].b, q};
  radix_sort(x, [](const Item& it) { return it.key; });
  // Gathered in place, cycle by cycle (place q takes the record at x[q].at), not into a sorted
  // copy: the records are the largest block a rebuild holds (80 bytes each, ~3 per particle).
  for (size_t q = 0; q < n; ++q) {
    if (x[q].at == q) continue;
    const HistoryRecord first = r[q];
    size_t to = q;
    while (x[to].at != q) {
      const size_t from = x[to].at;
      r[to] = r[from];
      x[to].at = to;  // (done)
      to = from;
    }
    r[to] = first;
    x[to].at = to;
  }
}

}  // namespace

void sort_unique(std::vector<HistoryRecord>& r) {
  if (r.size() < 4096)
    std::sort(r.begin(), r.end(), history_less);
  else
    radix_sort_records(r);
  r.erase(std::unique(r.begin(), r.end(),
                      [](const HistoryRecord& x, const HistoryRecord& y) { return x.a == y.a && x.b == y.b; }),
          r.end());
}

}  // namespace pardem
