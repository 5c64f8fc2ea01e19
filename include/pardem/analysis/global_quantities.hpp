#pragma once
// Global quantities of the packing (physics.md section 5), computed on the fly at output steps by
// collective reductions over all ranks. Sums are exact (ExactAccumulator), so every number is the
// same bits on any rank count. Each contact is counted once: by the rank that owns its lower-key
// particle.
#include <array>
#include <cstdint>
#include <vector>

#include "pardem/analysis/contact_tally.hpp"
#include "pardem/box/box.hpp"
#include "pardem/forces/forces.hpp"
#include "pardem/parallel/comm.hpp"
#include "pardem/particles/particle_store.hpp"

namespace pardem {

struct AnalysisContext {
  const Box* box = nullptr;
  Vec3 strain_reference = Vec3::Ones();  // box lengths at tau = 0 of the element test
  Vec3 strain_rate = Vec3::Zero();       // per axis, compression positive
  contact::LawParams law;
  BackgroundDamping damping;
  bool friction = true;  // mu > 0 (false: every contact counts as sliding)
};

struct GlobalQuantities {
  double volume = 0, volume_fraction = 0;
  Mat3 stress = Mat3::Zero();  // contact + kinetic, compression positive
  Mat3 stress_kinetic = Mat3::Zero();
  double pressure = 0, stress_dev = 0, s_dev = 0, s_dev_signed = 0;
  Mat3 fabric = Mat3::Zero();
  double f_dev = 0, f_dev_signed = 0;
  std::int64_t particles = 0, contacts = 0, rattlers = 0;
  double coordination = 0, coordination_nonrattler = 0;
  double e_kin = 0, e_kin_rot = 0, e_el_normal = 0, e_el_tangential = 0;
  double mean_fn = 0, mean_unbalanced = 0;  // <f_n>; <|sum of contact forces on p|> / <f_n>
  double inertial_number = 0;
  double frac_wsl = 0, frac_ssl = 0, frac_wst = 0, frac_sst = 0;  // sum to 1 (0 with no contacts)
  double max_overlap_ratio = 0;
  double mean_radius = 0, mean_density = 0;
};

// Deviatoric magnitude sqrt(3 J2) of the symmetric part of m, and its sign
// sign(m_zz - (m_xx + m_yy)/2).
double deviatoric_magnitude(const Mat3& m);
double deviatoric_sign(const Mat3& m);

// `tally`: the contacts of the evaluation being measured (its forces and velocities are the store's).
GlobalQuantities compute_global(const Comm& comm, const ParticleStore& s, const ContactTally& tally,
                                const AnalysisContext& ctx);

// Polar distributions over theta = arccos(n_z) (each contact counted for n and -n).
struct PolarDistribution {
  static constexpr int kBins = 18;
  std::array<double, kBins> theta{};        // bin centres (radians)
  std::array<std::int64_t, kBins> count{};  // contacts (each counted twice: n and -n)
  std::array<double, kBins> density{};      // P(theta): (C_b/C_tot)/(cos lo - cos hi); isotropic 1/2
  std::array<double, kBins> mean_fn{};
  std::array<double, kBins> mean_mobilization{};  // <|f_t| / (mu f_n)> (0 when mu = 0)
};

PolarDistribution compute_polar(const Comm& comm, const ContactTally& tally);

}  // namespace pardem
