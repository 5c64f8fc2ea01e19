#include "pardem/box/box.hpp"

#include <cmath>

namespace pardem {

void Box::set_lengths(const Vec3& lengths) {
  L_ = lengths;
  for (int a = 0; a < 3; ++a) {
    to_len_[a] = L_[a] * kTwoPowMinus64;
    to_fix_[a] = kTwoPow64 / L_[a];
  }
}

Vec3 Box::position(const FixedPos& p) const {
  return Vec3(static_cast<double>(p.c[0]) * to_len_[0], static_cast<double>(p.c[1]) * to_len_[1],
              static_cast<double>(p.c[2]) * to_len_[2]);
}

FixedPos Box::fixed(const Vec3& x) const {
  FixedPos p;
  for (int a = 0; a < 3; ++a) p.c[a] = frac_to_fixed(x[a] / L_[a]);
  return p;
}

}  // namespace pardem
