#pragma once
// Box-length histories used by the phases. All are diagonal (axis-aligned) deformations; other
// element tests (triaxial, pure shear) are other weights on the same paths.
#include "pardem/core/types.hpp"

namespace pardem {

// Half-cosine ramp from L0 (t = 0) to L1 (t = D), zero rate at both ends:
// L(t) = L1 + (L0 - L1) (1 + cos(pi t / D)) / 2.
Vec3 half_cosine_lengths(const Vec3& L0, const Vec3& L1, double t, double D);

// The element-test cycle: L_a(tau) = L_a0 (1 - e_a (1 - cos 2 pi tau) / 2), tau = t / period.
// tau = 0.5 is the maximum deformation, tau = 1 is back at L0. e_a = amplitude * weight_a.
struct CosineCycle {
  Vec3 L0 = Vec3::Ones();
  Vec3 e = Vec3::Zero();  // engineering strain per axis at tau = 0.5 (compression positive)
  double period = 1.0;

  Vec3 lengths(double tau) const;
  // Strain rate per axis, compression positive: -dL_a/dt / L_a.
  Vec3 strain_rate(double tau) const;
};

// Amplitude s such that prod_a (1 - s w_a) = volume_ratio (= v0 / v_max < 1): the strain that
// takes the volume fraction from v0 to v_max with weights w (w >= 0, not all zero).
double amplitude_for_volume_ratio(const Vec3& weights, double volume_ratio);

// Strain measures of the box L against the reference L0, compression positive.
Vec3 engineering_strain(const Vec3& L, const Vec3& L0);  // 1 - L/L0
Vec3 true_strain(const Vec3& L, const Vec3& L0);         // ln(L0/L)
// sqrt(((e1-e2)^2 + (e2-e3)^2 + (e3-e1)^2) / 2): equals |e_zz| for uniaxial strain.
double deviatoric_strain(const Vec3& e);

}  // namespace pardem

namespace pardem {
// Strain rate (compression positive, -dL/dt / L) of the half-cosine ramp at time t.
Vec3 half_cosine_rate(const Vec3& L0, const Vec3& L1, double t, double D);
}  // namespace pardem
