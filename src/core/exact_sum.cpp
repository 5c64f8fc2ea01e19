#include "pardem/core/exact_sum.hpp"

#include <cmath>

namespace pardem {

namespace {
__extension__ typedef __int128 int128_t;
__extension__ typedef unsigned __int128 uint128_t;
}  // namespace

void ExactAccumulator::add(double x) {
  if (x == 0.0) return;
  if (!std::isfinite(x)) {
    flags_ |= 1;
    return;
  }
  int e = 0;
  const double m = std::frexp(x, &e);                              // x = m 2^e, |m| in [0.5,1)
  std::int64_t mi = static_cast<std::int64_t>(std::ldexp(m, 53));  // exact, |mi| < 2^53
  int p = e - 53 - kMinExp;                                        // weight of mi's last bit
  if (p < 0) {
    if (p <= -63) return;           // below the resolution
    mi /= (std::int64_t(1) << -p);  // truncate toward zero
    p = 0;
    if (mi == 0) return;
  }
  const int li = p >> 5;
  if (li + 2 >= kLimbs) {
    flags_ |= 2;
    return;
  }
  int128_t v = static_cast<int128_t>(mi) * (static_cast<int128_t>(1) << (p & 31));
  limb_[li] += static_cast<std::int64_t>(v & 0xffffffff);
  v >>= 32;  // arithmetic shift: floor division, keeps the split exact for negative values
  limb_[li + 1] += static_cast<std::int64_t>(v & 0xffffffff);
  v >>= 32;
  limb_[li + 2] += static_cast<std::int64_t>(v);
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
