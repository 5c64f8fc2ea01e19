#include <cmath>

#include "pardem/contact/linear_spring_dashpot.hpp"
#include "pardem/core/constants.hpp"

namespace pardem::contact {

namespace {

PairTiming oscillator(double k, double gamma, double m_eff) {
  PairTiming t;
  t.m_red = m_eff;
  t.omega0 = std::sqrt(k / m_eff);
  t.eta = gamma / (2.0 * m_eff);
  const double w2 = t.omega0 * t.omega0 - t.eta * t.eta;
  t.overdamped = !(w2 > 0.0);
  t.tc = t.overdamped ? INFINITY : kPi / std::sqrt(w2);
  t.e_n = t.overdamped ? 0.0 : std::exp(-t.eta * t.tc);
  return t;
}
}  // namespace

PairTiming normal_timing(const LawParams& p, double m_i, double m_j) {
  return oscillator(p.kn, p.gamma_n, m_i * m_j / (m_i + m_j));
}

PairTiming tangential_timing(const LawParams& p, double m_i, double m_j) {
  return oscillator(p.kt, p.gamma_t, m_i * m_j / (m_i + m_j) / 3.5);
}

}  // namespace pardem::contact

namespace pardem::contact {

double hertz_max_overlap(const LawParams& p, double m_i, double m_j, double a_i, double a_j, double v) {
  const double m = m_i * m_j / (m_i + m_j);
  return std::pow(15.0 * m * v * v / (16.0 * p.hertz.e_star() * std::sqrt(reduced_radius(a_i, a_j))), 0.4);
}

// The undamped Hertz impact: tc = 2 (delta_max / v) int_0^1 dx / sqrt(1 - x^(5/2)), the integral
// (2/5) B(2/5, 1/2) = sqrt(pi) Gamma(7/5) / Gamma(9/10) = 1.4716.
PairTiming hertz_timing(const LawParams& p, double m_i, double m_j, double a_i, double a_j, double v) {
  PairTiming t;
  t.m_red = m_i * m_j / (m_i + m_j);
  const double dmax = hertz_max_overlap(p, m_i, m_j, a_i, a_j, v);
  const double sn = 2.0 * p.hertz.e_star() * std::sqrt(reduced_radius(a_i, a_j) * dmax);
  t.omega0 = std::sqrt(sn / t.m_red);
  t.eta = -2.0 * std::sqrt(5.0 / 6.0) * p.hertz.beta() * std::sqrt(sn * t.m_red) / (2.0 * t.m_red);
  t.tc = 2.0 * dmax / v * std::sqrt(kPi) * std::tgamma(1.4) / std::tgamma(0.9);
  t.e_n = p.hertz.restitution;
  t.overdamped = false;  // (e > 0: the Tsuji dashpot never stops the rebound)
  return t;
}

PairTiming hertz_tangential_timing(const LawParams& p, double m_i, double m_j, double a_i, double a_j, double v) {
  PairTiming t;
  t.m_red = m_i * m_j / (m_i + m_j) / 3.5;
  const double dmax = hertz_max_overlap(p, m_i, m_j, a_i, a_j, v);
  const double st = 8.0 * p.hertz.g_star() * std::sqrt(reduced_radius(a_i, a_j) * dmax);
  t.omega0 = std::sqrt(st / t.m_red);
  t.eta = -2.0 * std::sqrt(5.0 / 6.0) * p.hertz.beta() * std::sqrt(st * t.m_red * 3.5) / (2.0 * t.m_red);
  t.tc = kPi / t.omega0;
  t.e_n = p.hertz.restitution;
  t.overdamped = !(t.eta < t.omega0);
  return t;
}

}  // namespace pardem::contact
