#pragma once
// Exact, order-independent summation of doubles. The global quantities (stress, fabric, energies)
// are sums over contacts and particles spread across ranks; summing them in floating point would
// make the output depend on the rank count. An ExactAccumulator holds the sum as a fixed-point
// integer spread over 32-bit limbs, so any order of additions (and of ranks) gives the same bits.
// Range: bits from 2^-400 to 2^+400; smaller contributions are truncated (deterministically),
// larger ones set the overflow flag.
#include <array>
#include <cstdint>
#include <cstring>

namespace pardem {

class ExactAccumulator {
 public:
  static constexpr int kMinExp = -400;
  static constexpr int kLimbs = 28;  // 28 * 32 = 896 bits > 800 + carry room

  // Inline and libm-free (the bits of x are read directly): the minimiser's dot products add
  // 3N products per call, and frexp/ldexp made add 70 % of a minimisation (callgrind).
  void add(double x);
  double value() const;  // the sum, rounded to double (deterministic)
  bool overflow() const { return flags_ != 0; }
  void normalize();  // propagate carries: limbs in [0, 2^32), top limb signed
  void merge(const ExactAccumulator& o);
  void clear() {
    limb_.fill(0);
    adds_ = 0;
    flags_ = 0;
  }

  // Raw access for MPI reductions (normalize first; sums of normalized limbs over < 2^30 ranks fit).
  std::array<std::int64_t, kLimbs>& limbs() { return limb_; }
  const std::array<std::int64_t, kLimbs>& limbs() const { return limb_; }
  std::int64_t& flags() { return flags_; }

 private:
  std::array<std::int64_t, kLimbs> limb_{};
  std::int64_t adds_ = 0;
  std::int64_t flags_ = 0;  // non-zero: a non-finite or out-of-range value was added

  // zero, subnormal, below 2^kMinExp (truncated), too large (flag 2), inf/NaN (flag 1)
  void add_rare(std::uint64_t bits, std::uint64_t mantissa, int p, bool negative);
};

inline void ExactAccumulator::add(double x) {
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  const std::uint64_t mantissa = (bits & ((std::uint64_t(1) << 52) - 1)) | (std::uint64_t(1) << 52);
  const int p = static_cast<int>((bits >> 52) & 0x7ff) - 1075 - kMinExp;  // x = +-mantissa 2^(p + kMinExp)
  const bool negative = (bits >> 63) != 0;
  // One test for the common case: p in [0, 32 (kLimbs - 2)) holds normal numbers that fit; zero,
  // subnormals, tiny and out-of-range values and inf/NaN go the slow way.
  if (static_cast<unsigned>(p) >= 32u * (kLimbs - 2)) {
    add_rare(bits, mantissa, p, negative);
    return;
  }
  // mantissa 2^(p & 31) < 2^84 spread over three 32-bit limbs; a negative x subtracts them
  // (normalize() propagates the borrows, so the limbs hold the same integer either way).
  const int li = p >> 5, shift = p & 31;
  const std::uint64_t lo = mantissa << shift;                      // bits 0-63 of the shifted mantissa
  const std::uint64_t hi = shift ? mantissa >> (64 - shift) : 0;  // bits 64-83
  // Branch-free negation (x ^ s) - s, s = 0 or -1: signs of products are random, a branch on
  // them mispredicts every other add.
  const std::int64_t s = -static_cast<std::int64_t>(negative);
  limb_[li] += (static_cast<std::int64_t>(lo & 0xffffffff) ^ s) - s;
  limb_[li + 1] += (static_cast<std::int64_t>(lo >> 32) ^ s) - s;
  limb_[li + 2] += (static_cast<std::int64_t>(hi) ^ s) - s;
  if (++adds_ >= (std::int64_t(1) << 29)) normalize();
}

}  // namespace pardem
