#pragma once
// The contact law's parameters as io reads them from [contact] (io::Job::contact.law), and what
// follows from them for one contact: the elastic energies that the time series, the minimiser and
// the analysis sum (no formula of their own elsewhere). Two laws (docs/physics.md, "Contact laws"):
//   linear        the linear spring-dashpot of Luding 2008 (contact/linear_spring_dashpot.hpp);
//   hertz_mindlin Hertz's normal force and Mindlin's no-slip tangential spring from one elastic
//                 material, with the damping of Tsuji et al. 1992 in the form of LIGGGHTS / EDEM
//                 (contact/hertz_mindlin.hpp).
#include <cmath>

namespace pardem::contact {

enum class Model { Linear, HertzMindlin };

// One elastic material for every particle (Hertz-Mindlin): Young's modulus E, Poisson's ratio nu,
// the normal restitution coefficient e the damping is set for, and the solid density rho (of
// [particles]) that gives the pair's effective mass.
struct HertzMaterial {
  double youngs = 0, poisson = 0, restitution = 1, density = 0;
  // Effective moduli of two spheres of this material: 1/E* = 2 (1 - nu^2) / E, and with
  // G = E / (2 (1 + nu)), 1/G* = 2 (2 - nu) / G.
  double e_star() const { return youngs / (2.0 * (1.0 - poisson * poisson)); }
  double g_star() const { return youngs / (2.0 * (1.0 + poisson)) / (2.0 * (2.0 - poisson)); }
  // beta = ln e / sqrt(ln^2 e + pi^2) (<= 0; 0 for e = 1): the damping factor of the form
  // gamma = -2 sqrt(5/6) beta sqrt(S m*), S the tangent stiffness (LIGGGHTS, EDEM).
  double beta() const {
    const double l = std::log(restitution);
    return l / std::sqrt(l * l + 3.14159265358979323846 * 3.14159265358979323846);
  }
};

// Rolling and torsion resistance (Luding 2008; contact/rolling_torsion.hpp), for either law: springs
// k_r, k_o with dashpots gamma_r, gamma_o and Coulomb-like limits mu_r f_n, mu_o f_n (as forces at
// the reduced radius R*: the limiting torques are mu_r R* f_n and mu_o R* f_n). Off when both
// stiffnesses are 0.
struct RollingParams {
  double kr = 0, gamma_r = 0, mu_r = 0;  // rolling
  double ko = 0, gamma_o = 0, mu_o = 0;  // torsion
  bool on() const { return kr > 0.0 || ko > 0.0; }
};

// Linear: kn, kt, gamma_n, gamma_t are the springs and dashpots. Hertz-Mindlin: they are not used
// (io refuses them) and `hertz` holds the material. mu is the Coulomb limit of both.
struct LawParams {
  double kn = 0, kt = 0, gamma_n = 0, gamma_t = 0, mu = 0;
  Model model = Model::Linear;
  HertzMaterial hertz;
  RollingParams rolling;
  bool damped() const {
    return model == Model::Linear ? (gamma_n > 0.0 || gamma_t > 0.0) : hertz.restitution < 1.0;
  }
};

// A linear law from its five numbers (tests and tools; io fills the struct key by key).
inline LawParams linear_law(double kn, double kt, double gamma_n, double gamma_t, double mu) {
  LawParams p;
  p.kn = kn;
  p.kt = kt;
  p.gamma_n = gamma_n;
  p.gamma_t = gamma_t;
  p.mu = mu;
  return p;
}

// The effective radius R* = a_i a_j / (a_i + a_j) of a pair.
inline double reduced_radius(double ai, double aj) { return ai * aj / (ai + aj); }

// A contact's elastic energies: of its normal spring (linear kn delta^2 / 2; Hertz, the integral of
// (4/3) E* sqrt(R*) delta^(3/2): (8/15) E* sqrt(R*) delta^(5/2)) and of its tangential spring xi
// (kt |xi|^2 / 2, with Mindlin's kt = 8 G* sqrt(R* delta) at the present overlap).
inline double normal_energy(const LawParams& p, double delta, double ai, double aj) {
  if (p.model == Model::Linear) return 0.5 * p.kn * delta * delta;
  const double d = delta > 0.0 ? delta : 0.0;
  return 8.0 / 15.0 * p.hertz.e_star() * std::sqrt(reduced_radius(ai, aj)) * d * d * std::sqrt(d);
}
// The rolling and torsion springs' energies k_r |xi_r|^2 / 2 + k_o xi_o^2 / 2.
inline double rolling_energy(const LawParams& p, double xr2, double xo) {
  return 0.5 * p.rolling.kr * xr2 + 0.5 * p.rolling.ko * xo * xo;
}
inline double tangential_energy(const LawParams& p, double xi2, double delta, double ai, double aj) {
  if (p.model == Model::Linear) return 0.5 * p.kt * xi2;
  const double d = delta > 0.0 ? delta : 0.0;
  return 0.5 * 8.0 * p.hertz.g_star() * std::sqrt(reduced_radius(ai, aj) * d) * xi2;
}

// Bounds of a contact's normal and tangential stiffness for overlaps up to r_max between spheres
// up to r_max (the stress probe's integer scales; Engine::watch_stress). Hertz: the tangent
// stiffnesses 2 E* sqrt(R* delta) and 8 G* sqrt(R* delta) at R* = r_max / 2, delta = r_max.
struct Stiffness {
  double kn, kt;
};
inline Stiffness stiffness_bound(const LawParams& p, double r_max) {
  if (p.model == Model::Linear) return {p.kn, p.kt};
  const double root = r_max / std::sqrt(2.0);
  return {2.0 * p.hertz.e_star() * root, 8.0 * p.hertz.g_star() * root};
}

}  // namespace pardem::contact
