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
template <class R>
void radix_sort_records(std::vector<R>& r) {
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
    const R first = r[q];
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

template <class R>
void sort_unique(std::vector<R>& r) {
  if (r.size() < 4096)
    std::sort(r.begin(), r.end(), [](const R& x, const R& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
  else
    radix_sort_records(r);
  r.erase(std::unique(r.begin(), r.end(), [](const R& x, const R& y) { return x.a == y.a && x.b == y.b; }), r.end());
}
template void sort_unique(std::vector<HistoryRecord>& r);
template void sort_unique(std::vector<SpringRecord>& r);

std::vector<SpringRecord> spring_records(const std::vector<HistoryRecord>& r) {
  std::vector<SpringRecord> out(r.size());
  for (size_t k = 0; k < r.size(); ++k) out[k] = {r[k].a, r[k].b, r[k].xi, r[k].state};
  return out;
}

}  // namespace pardem
