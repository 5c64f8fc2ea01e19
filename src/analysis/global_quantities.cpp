#include "pardem/analysis/global_quantities.hpp"

#include <cmath>

#include "pardem/core/constants.hpp"

namespace pardem {

namespace {

// Channels of the first reduction, by name.
enum Ch {
  kStress = 0,     // 9
  kStressKin = 9,  // 9
  kFabric = 18,    // 9
  kSumFn = 27,
  kEkin,
  kEkinRot,
  kEelN,
  kEelT,
  kUnbalanced,
  kVolumeP,
  kMass,
  kRadius,
  kChannels
};
}  // namespace

double deviatoric_magnitude(const Mat3& m) {
  const Mat3 sym = 0.5 * (m + m.transpose());
  const double p = sym.trace() / 3.0;
  const Mat3 dev = sym - p * Mat3::Identity();
  return std::sqrt(1.5 * (dev.array() * dev.array()).sum());
}

double deviatoric_sign(const Mat3& m) {
  const double x = m(2, 2) - 0.5 * (m(0, 0) + m(1, 1));
  return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0);
}

namespace {

// The quantities from the reduced sums (acc: channels; cnt: particles, contacts, rattlers,
// contacts of non-rattlers, non-rattlers).
GlobalQuantities from_sums(const std::vector<ExactAccumulator>& acc, const std::vector<std::int64_t>& cnt,
                           const AnalysisContext& ctx) {
  GlobalQuantities g;
  const Box& box = *ctx.box;
  g.volume = box.volume();
  g.particles = cnt[0];
  g.contacts = cnt[1];
  g.rattlers = cnt[2];
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      g.stress_kinetic(a, b) = acc[kStressKin + 3 * a + b].value() / g.volume;
      g.stress(a, b) = acc[kStress + 3 * a + b].value() / g.volume + g.stress_kinetic(a, b);
      g.fabric(a, b) = acc[kFabric + 3 * a + b].value() / g.volume;
    }
  g.volume_fraction = acc[kVolumeP].value() / g.volume;
  g.pressure = g.stress.trace() / 3.0;
  g.stress_dev = deviatoric_magnitude(g.stress);
  g.s_dev = g.pressure > 0 ? g.stress_dev / g.pressure : 0.0;
  g.s_dev_signed = g.s_dev * deviatoric_sign(g.stress);
  g.f_dev = deviatoric_magnitude(g.fabric);
  g.f_dev_signed = g.f_dev * deviatoric_sign(g.fabric);
  g.coordination = g.particles > 0 ? 2.0 * g.contacts / g.particles : 0.0;
  g.coordination_nonrattler = cnt[4] > 0 ? static_cast<double>(cnt[3]) / cnt[4] : 0.0;
  g.e_kin = acc[kEkin].value();
  g.e_kin_rot = acc[kEkinRot].value();
  g.e_el_normal = acc[kEelN].value();
  g.e_el_tangential = acc[kEelT].value();
  g.mean_fn = g.contacts > 0 ? acc[kSumFn].value() / g.contacts : 0.0;
  g.mean_unbalanced = (g.particles > 0 && g.mean_fn > 0) ? acc[kUnbalanced].value() / g.particles / g.mean_fn : 0.0;
  g.mean_radius = g.particles > 0 ? acc[kRadius].value() / g.particles : 0.0;
  g.mean_density = acc[kMass].value() / acc[kVolumeP].value();
  const double rate = ctx.strain_rate.cwiseAbs().maxCoeff();
  g.inertial_number = g.pressure > 0 ? rate * 2.0 * g.mean_radius * std::sqrt(g.mean_density / g.pressure)
                                     : (rate > 0 ? INFINITY : 0.0);

  return g;
}

// Fractions of weak/strong and sliding/sticking contacts: they need the global mean normal
// force, so a second (integer) reduction.
void add_contact_classes(const Comm& comm, const ContactTally& tally, const AnalysisContext& ctx, GlobalQuantities& g) {
  std::vector<std::int64_t> cls(4, 0);  // wsl, ssl, wst, sst
  const std::vector<double>& fn = tally.normal_forces();
  const std::vector<std::uint8_t>& sliding = tally.sliding();
  for (size_t k = 0; k < fn.size(); ++k) {
    const bool strong = !(fn[k] < g.mean_fn);
    const bool slides = !ctx.friction || sliding[k] != 0;
    ++cls[(slides ? 0 : 2) + (strong ? 1 : 0)];
  }
  comm.sum_inplace(cls);
  if (g.contacts > 0) {
    const double nc = static_cast<double>(g.contacts);
    g.frac_wsl = cls[0] / nc;
    g.frac_ssl = cls[1] / nc;
    g.frac_wst = cls[2] / nc;
    g.frac_sst = cls[3] / nc;
  }
}

}  // namespace

GlobalQuantities compute_global(const Comm& comm, const ParticleStore& s, const ContactTally& tally,
                                const AnalysisContext& ctx) {
  std::vector<ExactAccumulator> acc(kChannels);
  std::vector<std::int64_t> cnt(3, 0);  // particles, contacts, rattlers
  // (a released tally, after its output step, has no counts: no contacts, as freed samples had)
  const bool counted = tally.contacts_of_owned().size() == static_cast<size_t>(s.n_owned);
  const std::vector<int> none(counted ? 0 : static_cast<size_t>(s.n_owned), 0);
  const std::vector<int>& z = counted ? tally.contacts_of_owned() : none;
  using T = ContactTally;
  for (int k = 0; k < 9; ++k) {
    acc[kStress + k] = tally.sums()[T::kStress + k];
    acc[kFabric + k] = tally.sums()[T::kFabric + k];
  }
  acc[kSumFn] = tally.sums()[T::kSumFn];
  acc[kEelN] = tally.sums()[T::kElasticNormal];
  acc[kEelT] = tally.sums()[T::kElasticTangential];
  cnt[1] = tally.contacts();
  const int zmin = ctx.friction ? 2 : 4;  // rattlers: fewer contacts than this (physics.md 5)
  std::vector<std::int64_t> zc(2, 0);     // contacts of non-rattlers, non-rattlers
  for (Index i = 0; i < s.n_owned; ++i) {
    ++cnt[0];
    const Vec3& v = s.v[i];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) acc[kStressKin + 3 * a + b].add(s.mass[i] * v[a] * v[b]);
    acc[kEkin].add(0.5 * s.mass[i] * v.squaredNorm());
    if (ctx.friction) acc[kEkinRot].add(0.5 * s.inertia[i] * s.w[i].squaredNorm());
    // Contact force on p: the total minus the background damping added after the contacts.
    const Vec3 fc = s.force(i) + ctx.damping.translational * s.vp[i];
    acc[kUnbalanced].add(fc.norm());
    acc[kVolumeP].add(sphere_volume(s.radius[i]));
    acc[kMass].add(s.mass[i]);
    acc[kRadius].add(s.radius[i]);
    if (z[i] < zmin)
      ++cnt[2];
    else {
      zc[0] += z[i];
      ++zc[1];
    }
  }
  comm.sum_inplace(acc);
  cnt.insert(cnt.end(), zc.begin(), zc.end());
  comm.sum_inplace(cnt);

  GlobalQuantities g = from_sums(acc, cnt, ctx);
  add_contact_classes(comm, tally, ctx, g);
  return g;
}

PolarDistribution compute_polar(const Comm& comm, const ContactTally& tally) {
  constexpr int B = PolarDistribution::kBins;
  static_assert(B == ContactTally::kPolarBins, "the tally's bins are the distribution's");
  PolarDistribution pd;
  std::vector<ExactAccumulator> acc = tally.polar_sums();
  std::vector<std::int64_t> cnt(tally.polar_count().begin(), tally.polar_count().end());
  const double width = kPi / B;
  comm.sum_inplace(acc);
  comm.sum_inplace(cnt);
  std::int64_t total = 0;
  for (int b = 0; b < B; ++b) total += cnt[b];
  for (int b = 0; b < B; ++b) {
    const double lo = b * width, hi = (b + 1) * width;
    pd.theta[b] = 0.5 * (lo + hi);
    pd.count[b] = cnt[b];
    pd.density[b] = total > 0 ? (static_cast<double>(cnt[b]) / total) / (std::cos(lo) - std::cos(hi)) : 0.0;
    pd.mean_fn[b] = cnt[b] > 0 ? acc[b].value() / cnt[b] : 0.0;
    pd.mean_mobilization[b] = cnt[b] > 0 ? acc[B + b].value() / cnt[b] : 0.0;
  }
  return pd;
}

}  // namespace pardem
