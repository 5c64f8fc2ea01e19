#pragma once
// The analysis's share of a recording force evaluation, folded in as the force loop hands over
// its touching pairs (forces/forces.hpp SampleSink): the exact sums over contacts of the stress,
// fabric, normal force and elastic energies, the polar bins, each owned particle's contact count,
// and the normal force and sliding bit of each contact (the weak/strong classes need the global
// mean first). About 9 bytes per contact and 4 per particle, where a sample per contact was 128.
// Each contact is counted once: by the rank that owns its lower-key member (`lo`). Sums are exact
// (ExactAccumulator), so the order in which the pairs come does not change any bit.
#include <array>
#include <cstdint>
#include <vector>

#include "pardem/contact/law_params.hpp"
#include "pardem/core/exact_sum.hpp"
#include "pardem/forces/forces.hpp"
#include "pardem/particles/particle_store.hpp"

namespace pardem {

class ContactTally final : public SampleSink {
 public:
  static constexpr int kPolarBins = 18;
  // Channels of sums(), by name.
  enum Channel { kStress = 0, kFabric = 9, kSumFn = 18, kElasticNormal, kElasticTangential, kChannels };

  // Empties it for an evaluation of `s` under `law`; `expected`: contacts to reserve room for.
  void begin(const ParticleStore& s, const contact::LawParams& law, size_t expected);
  void take(const ParticleStore& s, const ContactSample* c, size_t n) override;
  // Frees the per-contact and per-particle arrays and empties the sums (after the evaluation's
  // measurements): a released tally counts no contacts.
  void release();
  // Keep every counted contact's whole sample too (snapshots, tests), from the next begin().
  void keep_samples(bool on) { keep_ = on; }

  const std::vector<ExactAccumulator>& sums() const { return sums_; }  // this rank's, not reduced
  std::int64_t contacts() const { return static_cast<std::int64_t>(fn_.size()); }
  const std::vector<int>& contacts_of_owned() const { return z_; }  // per owned particle
  const std::vector<double>& normal_forces() const { return fn_; }  // per counted contact
  const std::vector<std::uint8_t>& sliding() const { return sliding_; }
  const std::vector<ContactSample>& samples() const { return kept_; }  // with keep_samples(true)
  // Polar bins over theta = arccos(n_z), each contact counted for n and -n: counts, and the sums
  // of f_n and of the mobilisation |f_t| / (mu f_n) (0 when mu = 0).
  const std::array<std::int64_t, kPolarBins>& polar_count() const { return polar_count_; }
  const std::vector<ExactAccumulator>& polar_sums() const { return polar_; }  // fn: [0, B), mob: [B, 2B)
  size_t bytes() const;

 private:
  void take_one(const ParticleStore& s, const ContactSample& c);

  contact::LawParams law_;
  bool keep_ = false;
  std::vector<ExactAccumulator> sums_ = std::vector<ExactAccumulator>(kChannels);
  std::vector<ExactAccumulator> polar_ = std::vector<ExactAccumulator>(2 * kPolarBins);
  std::array<std::int64_t, kPolarBins> polar_count_{};
  std::vector<int> z_;
  std::vector<double> fn_;
  std::vector<std::uint8_t> sliding_;
  std::vector<ContactSample> kept_;
};

}  // namespace pardem
