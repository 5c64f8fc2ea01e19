#pragma once
// An LSD radix sort by a 64-bit key: 16-bit digits, stable, a pass skipped when its digit is the
// same for every element (the high digits of small ids and places). The contact histories
// (particles/) and the pair list (neighbors/) are sorted by it at every rebuild: ~4x faster than
// std::sort on the ~40000 entries of the N = 9261 bench job (docs/performance.md, issue 15).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace pardem {

// `key(element)` gives the element's std::uint64_t key; equal keys keep their order.
template <class T, class Key>
void radix_sort(std::vector<T>& x, Key key) {
  std::vector<T> y(x.size());
  std::vector<std::size_t> start(65537);
  for (int shift = 0; shift < 64; shift += 16) {
    std::fill(start.begin(), start.end(), 0);
    for (const T& v : x) ++start[(key(v) >> shift & 0xFFFF) + 1];
    if (std::find(start.begin() + 1, start.end(), x.size()) != start.end()) continue;  // one digit
    for (std::size_t d = 1; d < start.size(); ++d) start[d] += start[d - 1];
    for (const T& v : x) y[start[key(v) >> shift & 0xFFFF]++] = v;
    x.swap(y);
  }
}

}  // namespace pardem
