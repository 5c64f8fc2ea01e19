#include "pardem/analysis/contact_tally.hpp"

#include <algorithm>
#include <cmath>

#include "pardem/core/constants.hpp"
#include "pardem/core/memory.hpp"

namespace pardem {

void ContactTally::begin(const ParticleStore& s, const contact::LawParams& law, size_t expected) {
  law_ = law;
  for (auto& a : sums_) a.clear();
  for (auto& a : polar_) a.clear();
  polar_count_.fill(0);
  z_.assign(static_cast<size_t>(s.n_owned), 0);
  fn_.clear();
  sliding_.clear();
  kept_.clear();
  // Reserved at once: a regrowth would hold the old and the new block together.
  fn_.reserve(expected);
  sliding_.reserve(expected);
  if (keep_) kept_.reserve(expected);
}

void ContactTally::release() {  // (then it counts no contacts, as the freed samples did)
  for (auto& a : sums_) a.clear();
  for (auto& a : polar_) a.clear();
  polar_count_.fill(0);
  std::vector<int>().swap(z_);
  std::vector<double>().swap(fn_);
  std::vector<std::uint8_t>().swap(sliding_);
  std::vector<ContactSample>().swap(kept_);
}

void ContactTally::take(const ParticleStore& s, const ContactSample* c, size_t n) {
  for (size_t k = 0; k < n; ++k) take_one(s, c[k]);
}

void ContactTally::take_one(const ParticleStore& s, const ContactSample& c) {
  if (s.owned(c.lo)) ++z_[static_cast<size_t>(c.lo)];
  if (s.owned(c.hi)) ++z_[static_cast<size_t>(c.hi)];
  if (!s.owned(c.lo)) return;  // counted by the rank owning lo
  const double ai = s.radius[c.lo], aj = s.radius[c.hi];
  const Vec3 f = c.fn * c.n + c.ft;  // force on lo from hi
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      sums_[kStress + 3 * a + b].add(f[a] * c.d[b]);
      sums_[kFabric + 3 * a + b].add((sphere_volume(ai) + sphere_volume(aj)) * c.n[a] * c.n[b]);
    }
  sums_[kSumFn].add(c.fn);
  sums_[kElasticNormal].add(contact::normal_energy(law_, c.delta, ai, aj));
  const bool friction = law_.mu > 0.0;
  if (friction) sums_[kElasticTangential].add(contact::tangential_energy(law_, c.xi.squaredNorm(), c.delta, ai, aj));
  fn_.push_back(c.fn);
  sliding_.push_back(c.sliding ? 1 : 0);
  if (keep_) kept_.push_back(c);

  constexpr int B = kPolarBins;
  const double theta = std::acos(std::max(-1.0, std::min(1.0, c.n[2])));
  int bin = static_cast<int>(theta / (kPi / B));
  if (bin >= B) bin = B - 1;
  const double mob = (friction && c.fn > 0) ? c.ft.norm() / (law_.mu * c.fn) : 0.0;
  for (int b : {bin, B - 1 - bin}) {  // n and -n
    ++polar_count_[static_cast<size_t>(b)];
    polar_[static_cast<size_t>(b)].add(c.fn);
    polar_[static_cast<size_t>(B + b)].add(mob);
  }
}

size_t ContactTally::bytes() const { return bytes_of(z_) + bytes_of(fn_) + bytes_of(sliding_) + bytes_of(kept_); }

}  // namespace pardem
