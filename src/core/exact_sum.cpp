#include "pardem/core/exact_sum.hpp"

#include <cmath>

namespace pardem {

namespace {
__extension__ typedef unsigned __int128 uint128_t;
}  // namespace

// Values outside add()'s fast range. Bits below 2^kMinExp are dropped, truncating the magnitude
// toward zero (the same for either sign, so the sum stays order-independent).
void ExactAccumulator::add_rare(std::uint64_t bits, std::uint64_t mantissa, int p, bool negative) {
  const int biased = static_cast<int>((bits >> 52) & 0x7ff);
  if (biased == 0x7ff) {  // inf or NaN
    flags_ |= 1;
    return;
  }
  if (biased == 0) return;  // zero or subnormal: far below 2^kMinExp
  if (p >= 0) {             // above 2^(32 kLimbs - 64 + kMinExp): out of range
    flags_ |= 2;
    return;
  }
  if (p <= -63) return;                     // mantissa < 2^53: nothing is left
  const std::uint64_t m = mantissa >> -p;  // < 2^52: two limbs
  if (m == 0) return;
  const auto l0 = static_cast<std::int64_t>(m & 0xffffffff), l1 = static_cast<std::int64_t>(m >> 32);
  limb_[0] += negative ? -l0 : l0;
  limb_[1] += negative ? -l1 : l1;
  if (++adds_ >= (std::int64_t(1) << 29)) normalize();
}

void ExactAccumulator::normalize() {
  for (int k = 0; k + 1 < kLimbs; ++k) {
    const std::int64_t carry = limb_[k] >> 32;  // floor(limb / 2^32)
    limb_[k] -= carry * (std::int64_t(1) << 32);
    limb_[k + 1] += carry;
  }
  adds_ = 0;
}

void ExactAccumulator::merge(const ExactAccumulator& o) {
  ExactAccumulator b = o;
  b.normalize();
  normalize();
  for (int k = 0; k < kLimbs; ++k) limb_[k] += b.limb_[k];
  flags_ |= b.flags_;
  normalize();
}

double ExactAccumulator::value() const {
  ExactAccumulator a = *this;
  a.normalize();
  const bool negative = a.limb_[kLimbs - 1] < 0;
  if (negative) {  // two's-complement negate across limbs, so we round a magnitude
    std::int64_t carry = 1;
    for (int k = 0; k < kLimbs; ++k) {
      std::int64_t w = (~a.limb_[k] & 0xffffffff) + carry;
      carry = w >> 32;
      a.limb_[k] = w & 0xffffffff;
    }
  }
  int top = kLimbs - 1;
  while (top >= 0 && a.limb_[top] == 0) --top;
  if (top < 0) return 0.0;
  // The top three limbs (96 bits) plus a sticky bit for anything below are more than enough
  // for a correctly rounded 53-bit result.
  uint128_t head = 0;
  int low = top - 2;
  for (int k = top; k >= low; --k) head = (head << 32) | (k >= 0 ? static_cast<std::uint64_t>(a.limb_[k]) : 0u);
  bool sticky = false;
  for (int k = low - 1; k >= 0; --k) sticky |= a.limb_[k] != 0;
  head = (head << 1) | (sticky ? 1u : 0u);
  const double mag = std::ldexp(static_cast<double>(head), 32 * low - 1 + kMinExp);
  return negative ? -mag : mag;
}

}  // namespace pardem
