#pragma once
// Block distribution of n rows (particle ids 0..n-1, or file rows) over p ranks: rank r holds
// [block_begin(n, p, r), block_begin(n, p, r + 1)). Used for checkpoint rows and for the id
// directory that tells which rank owns a particle.
#include <cstdint>

#include "pardem/core/fixed_point.hpp"

namespace pardem {

inline std::int64_t block_begin(std::int64_t n, int p, int r) {
  return static_cast<std::int64_t>((static_cast<uint128_t>(n) * static_cast<unsigned>(r)) / static_cast<unsigned>(p));
}

inline int block_of(std::int64_t id, std::int64_t n, int p) {
  int r = static_cast<int>((static_cast<uint128_t>(id) * static_cast<unsigned>(p)) / static_cast<std::uint64_t>(n));
  while (r + 1 < p && block_begin(n, p, r + 1) <= id) ++r;
  while (r > 0 && block_begin(n, p, r) > id) --r;
  return r;
}

}  // namespace pardem
