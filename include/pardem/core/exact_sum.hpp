#pragma once
// Exact, order-independent summation of doubles. The global quantities (stress, fabric, energies)
// are sums over contacts and particles spread across ranks; summing them in floating point would
// make the output depend on the rank count. An ExactAccumulator holds the sum as a fixed-point
// integer spread over 32-bit limbs, so any order of additions (and of ranks) gives the same bits.
// Range: bits from 2^-400 to 2^+400; smaller contributions are truncated (deterministically),
// larger ones set the overflow flag.
#include <array>
#include <cstdint>

namespace pardem {

class ExactAccumulator {
 public:
  static constexpr int kMinExp = -400;
  static constexpr int kLimbs = 28;  // 28 * 32 = 896 bits > 800 + carry room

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
};

}  // namespace pardem
