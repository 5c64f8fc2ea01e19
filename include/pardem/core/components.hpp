#pragma once
// A vector of 3-vectors as one flat array of 3 n numbers (x, y, z per element), for the loops that
// the compiler vectorises. nullptr for an empty vector: `v.data()->data()` there is a member call
// through a null pointer, undefined behaviour even when the loop then reads nothing.
#include "pardem/core/fixed_point.hpp"
#include "pardem/core/types.hpp"

#include <vector>

namespace pardem {

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 holds three doubles, no padding");
static_assert(sizeof(FixedPos) == 3 * sizeof(std::uint64_t), "FixedPos holds three words");

inline double* components(std::vector<Vec3>& v) { return v.empty() ? nullptr : v.front().data(); }
inline const double* components(const std::vector<Vec3>& v) { return v.empty() ? nullptr : v.front().data(); }
inline std::uint64_t* components(std::vector<FixedPos>& v) { return v.empty() ? nullptr : v.front().c; }
inline const std::uint64_t* components(const std::vector<FixedPos>& v) { return v.empty() ? nullptr : v.front().c; }

}  // namespace pardem
