#pragma once
// One particle's complete state as a plain row: the unit in which starting states, checkpoints
// and redistributions move particles between ranks (trivially copyable: sent as bytes).
#include <cstdint>

#include "pardem/core/fixed_point.hpp"
#include "pardem/core/types.hpp"

namespace pardem {

struct ParticleRow {
  GlobalId id = 0;
  std::uint32_t unused = 0;
  FixedPos pos{}, pos_ref{};  // fixed-point fractions of the box; pos_ref: at the last rebuild
  std::uint64_t key = 0;      // summation-order key of the last rebuild (0: compute one)
  double radius = 0, mass = 0, inertia = 0;
  double v[3] = {0, 0, 0}, w[3] = {0, 0, 0}, f[3] = {0, 0, 0}, t[3] = {0, 0, 0};
};

}  // namespace pardem
