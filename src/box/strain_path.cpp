#include "pardem/box/strain_path.hpp"

#include <cmath>
#include <stdexcept>

#include "pardem/core/constants.hpp"

namespace pardem {

Vec3 half_cosine_lengths(const Vec3& L0, const Vec3& L1, double t, double D) {
  const double s = (1.0 + std::cos(kPi * std::min(std::max(t / D, 0.0), 1.0))) / 2.0;
  return L1 + (L0 - L1) * s;
}

Vec3 CosineCycle::lengths(double tau) const {
  const double c = (1.0 - std::cos(2.0 * kPi * tau)) / 2.0;
  Vec3 L;
  for (int a = 0; a < 3; ++a) L[a] = L0[a] * (1.0 - e[a] * c);
  return L;
}

Vec3 CosineCycle::strain_rate(double tau) const {
  const double dc = kPi * std::sin(2.0 * kPi * tau) / period;  // d/dt of (1 - cos)/2
  const Vec3 L = lengths(tau);
  Vec3 r;
  for (int a = 0; a < 3; ++a) r[a] = L0[a] * e[a] * dc / L[a];
  return r;
}

double amplitude_for_volume_ratio(const Vec3& w, double ratio) {
  if (!(ratio > 0.0 && ratio < 1.0)) throw std::invalid_argument("volume ratio must be in (0,1)");
  const double wmax = w.maxCoeff();
  if (!(wmax > 0.0)) throw std::invalid_argument("weights must not all be zero");
  // f(s) = prod(1 - s w_a) decreases from 1 (s = 0) to 0 (s = 1/wmax): bisection is exact enough
  // and has no special cases.
  double lo = 0.0, hi = 1.0 / wmax;
  for (int it = 0; it < 200; ++it) {
    const double s = 0.5 * (lo + hi);
    const double f = (1.0 - s * w[0]) * (1.0 - s * w[1]) * (1.0 - s * w[2]);
    (f > ratio ? lo : hi) = s;
  }
  return 0.5 * (lo + hi);
}

Vec3 engineering_strain(const Vec3& L, const Vec3& L0) {
  return Vec3(1.0 - L[0] / L0[0], 1.0 - L[1] / L0[1], 1.0 - L[2] / L0[2]);
}

Vec3 true_strain(const Vec3& L, const Vec3& L0) {
  return Vec3(std::log(L0[0] / L[0]), std::log(L0[1] / L[1]), std::log(L0[2] / L[2]));
}

double deviatoric_strain(const Vec3& e) {
  const double a = e[0] - e[1], b = e[1] - e[2], c = e[2] - e[0];
  return std::sqrt((a * a + b * b + c * c) / 2.0);
}

}  // namespace pardem

namespace pardem {
Vec3 half_cosine_rate(const Vec3& L0, const Vec3& L1, double t, double D) {
  const double x = std::min(std::max(t / D, 0.0), 1.0);
  const Vec3 L = half_cosine_lengths(L0, L1, t, D);
  const double ds = -kPi / (2.0 * D) * std::sin(kPi * x);  // d/dt of (1 + cos(pi t/D))/2
  Vec3 r;
  for (int a = 0; a < 3; ++a) r[a] = -(L0[a] - L1[a]) * ds / L[a];
  return r;
}
}  // namespace pardem
