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
