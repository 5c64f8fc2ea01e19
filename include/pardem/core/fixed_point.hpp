#pragma once
// Positions are stored as fractional box coordinates in 64-bit fixed point: s in [0,1) is the
// integer u = s * 2^64. Three properties make the engine simple and exactly reproducible:
//  * the periodic wrap is the free modulo-2^64 of unsigned arithmetic, so it is exact and it does
//    not matter on which step or rank it "happens";
//  * the difference of two positions read as a signed integer is the minimum image, so the pair
//    kernel needs no periodic image offsets and ghosts carry their owner's coordinates unchanged;
//  * an affine deformation of the box changes no stored position (particles follow the box).
// Resolution is L * 2^-64 (2e-18 for L = 40), finer than a double's ulp of a coordinate.
#include <cmath>
#include <cstdint>

namespace pardem {

__extension__ typedef unsigned __int128 uint128_t;  // GCC/Clang extension, for exact scaling

struct FixedPos {
  std::uint64_t c[3];
};

constexpr double kTwoPow64 = 18446744073709551616.0;
constexpr double kTwoPowMinus64 = 1.0 / 18446744073709551616.0;

// Fractional coordinate (any real number, reduced modulo 1) to fixed point.
inline std::uint64_t frac_to_fixed(double s) {
  double f = s - std::floor(s);
  if (!(f < 1.0)) f = 0.0;  // s - floor(s) can round up to 1
  return static_cast<std::uint64_t>(f * kTwoPow64);
}

inline double fixed_to_frac(std::uint64_t u) { return static_cast<double>(u) * kTwoPowMinus64; }

// Signed minimum-image difference a - b in units of 2^-64 box lengths.
inline std::int64_t fixed_delta(std::uint64_t a, std::uint64_t b) { return static_cast<std::int64_t>(a - b); }

// The minimum image, once: the signed difference a - b of one coordinate as a length
// (to_length = L / 2^64). Every distance in the engine is this.
inline double fixed_separation(std::uint64_t a, std::uint64_t b, double to_length) {
  return static_cast<double>(fixed_delta(a, b)) * to_length;
}

// Advance a coordinate by a physical displacement dx in a box of length L (scale = 2^64 / L).
// |dx| must be below L/2; the rounding is deterministic.
inline std::uint64_t fixed_advance(std::uint64_t u, double dx, double scale_to_fixed) {
  return u + static_cast<std::uint64_t>(std::llrint(dx * scale_to_fixed));
}

// Which of n equal slabs along one axis holds u: floor(u * n / 2^64), exact.
inline unsigned fixed_slab(std::uint64_t u, unsigned n) {
  return static_cast<unsigned>((static_cast<uint128_t>(u) * n) >> 64);
}

// Lower boundary of slab k of n: ceil(k * 2^64 / n), so that fixed_slab(boundary) == k.
inline std::uint64_t fixed_slab_begin(unsigned k, unsigned n) {
  if (k == 0) return 0;
  uint128_t num = static_cast<uint128_t>(k) << 64;
  return static_cast<std::uint64_t>((num + n - 1) / n);
}

}  // namespace pardem
