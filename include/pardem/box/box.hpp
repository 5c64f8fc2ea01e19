#pragma once
// The periodic cuboid [0,Lx) x [0,Ly) x [0,Lz). Positions live in fixed-point fractional
// coordinates (core/fixed_point.hpp), so changing the lengths deforms the packing affinely.
#include <cmath>

#include "pardem/core/fixed_point.hpp"
#include "pardem/core/types.hpp"

namespace pardem {

class Box {
 public:
  Box() : Box(Vec3(1.0, 1.0, 1.0)) {}
  explicit Box(const Vec3& lengths) { set_lengths(lengths); }

  void set_lengths(const Vec3& lengths);
  const Vec3& lengths() const { return L_; }
  double length(int a) const { return L_[a]; }
  double volume() const { return L_[0] * L_[1] * L_[2]; }
  double min_length() const { return L_.minCoeff(); }

  // Fixed-point units to length along axis a, and back.
  double to_length(int a) const { return to_len_[a]; }
  double to_fixed(int a) const { return to_fix_[a]; }

  Vec3 position(const FixedPos& p) const;                        // in [0, L)
  FixedPos fixed(const Vec3& x) const;                           // any x, wrapped into the box
  Vec3 separation(const FixedPos& a, const FixedPos& b) const {  // minimum image of a - b
    return Vec3(fixed_separation(a.c[0], b.c[0], to_len_[0]), fixed_separation(a.c[1], b.c[1], to_len_[1]),
                fixed_separation(a.c[2], b.c[2], to_len_[2]));
  }

 private:
  Vec3 L_, to_len_, to_fix_;
};

// The minimum image of a difference of real coordinates in a box of lengths L (for placing
// particles before they have fixed-point positions).
inline Vec3 minimum_image(Vec3 d, const Vec3& L) {
  for (int a = 0; a < 3; ++a) d[a] -= L[a] * std::round(d[a] / L[a]);
  return d;
}

}  // namespace pardem
