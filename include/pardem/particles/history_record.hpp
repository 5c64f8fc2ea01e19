#pragma once
// A contact's history outside the pair list: keyed by the canonical pair of global ids (a < b),
// with the tangential spring oriented from a to b. This is what migrates with particles, what a
// rebuilt pair list looks up, and what checkpoints store (sorted, so independent of rank count).
#include <algorithm>
#include <cstdint>
#include <vector>

#include "pardem/core/types.hpp"

namespace pardem {

enum ContactState : std::uint8_t { kTouching = 1u, kSliding = 2u };

struct HistoryRecord {
  static constexpr bool kRolling = true;
  GlobalId a = 0, b = 0;  // a < b
  Vec3 xi = Vec3::Zero();
  Vec3 xr = Vec3::Zero();  // rolling spring (zero without rolling resistance; no orientation)
  double xo = 0.0;         // torsion spring
  std::uint8_t state = 0;
};

// The same without the rolling and torsion springs: what a rebuild of a job without rolling
// resistance carries (40 bytes, not 72: the records of every touching pair are the largest block
// a rebuild holds, ~2.6 per particle in a dense packing).
struct SpringRecord {
  static constexpr bool kRolling = false;
  GlobalId a = 0, b = 0;  // a < b
  Vec3 xi = Vec3::Zero();
  std::uint8_t state = 0;
};

inline bool history_less(const HistoryRecord& x, const HistoryRecord& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; }

// Sorts by (a, b) and drops duplicates (copies of one pair held by two ranks are identical).
// Every rebuild does this (src/particles/history_record.cpp: a radix sort). R: HistoryRecord or
// SpringRecord.
template <class R>
void sort_unique(std::vector<R>& r);

// The records without their rolling and torsion springs (a job without rolling resistance).
std::vector<SpringRecord> spring_records(const std::vector<HistoryRecord>& r);

}  // namespace pardem
