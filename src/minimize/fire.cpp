// FIRE (Bitzek et al., PRL 97, 170201 (2006)) with the corrections of FIRE 2.0 (Guenole et al.,
// Comput. Mater. Sci. 175, 109584 (2020)): semi-implicit Euler, half-step back-off on uphill
// motion, an initial delay. Unit mass per degree of freedom (the minimum does not depend on the
// masses); every reduction is exact, so the trajectory is the same bits on any rank count.
#include <algorithm>
#include <cmath>
#include <vector>

#include "pardem/core/error.hpp"
#include "pardem/minimize/exact_reductions.hpp"
#include "tao_solver.hpp"

namespace pardem::minimize {

namespace {
constexpr int kDelay = 5;              // N_delay: steps downhill before dt grows
constexpr double kGrow = 1.1;          // f_inc
constexpr double kShrink = 0.5;        // f_dec
constexpr double kAlphaStart = 0.1;    // alpha_start
constexpr double kAlphaShrink = 0.99;  // f_alpha
constexpr long kMaxUphill = 2000;      // N_negative,max: consecutive uphill steps before giving up
}  // namespace

Result solve_fire(const Comm& comm, Objective& objective, const Settings& s, Monitor monitor, void* monitor_ctx) {
  const std::size_t n = 3 * objective.n_owned();
  std::vector<double> u(n, 0.0), v(n, 0.0), grad(n);
  const double particles = static_cast<double>(comm.sum(static_cast<std::int64_t>(objective.n_owned())));
  // Semi-implicit Euler is stable for dt < 2 / sqrt(lambda_max); dt_max stays at half of that.
  const double dt_max = 1.0 / std::sqrt(objective.stiffness_bound());
  const double dt_min = 0.02 * dt_max;
  double dt = 0.1 * dt_max, alpha = kAlphaStart;
  long downhill = 0, uphill = 0;

  Result r;
  r.energy = objective.evaluate(u.data(), grad.data());
  r.evaluations = 1;
  for (long it = 0;; ++it) {
    r.max_force = max_abs(comm, grad.data(), n);
    r.force_scale = objective.force_scale();
    r.iterations = it;
    if (monitor) monitor(monitor_ctx, it, r.evaluations, r.residual());
    // (below the energy floor first: a packing that lost every contact has F = 0 too)
    if (r.energy < s.energy_floor * particles) {
      r.stop = Stop::Unjammed;
      break;
    }
    if (r.max_force == 0.0 || (r.force_scale > 0 && r.residual() < s.force_tolerance)) {
      r.stop = Stop::Converged;
      break;
    }
    if (it >= s.max_iterations) {
      r.stop = Stop::MaxIterations;
      break;
    }
    if (it > 0 && objective.wants_new_reference()) {
      r.stop = Stop::NewReference;
      break;
    }
    // Power P = F . v with F = -grad.
    const double power = -exact_dot(comm, grad.data(), v.data(), n);
    if (power > 0) {
      uphill = 0;
      if (++downhill > kDelay) {
        dt = std::min(dt * kGrow, dt_max);
        alpha *= kAlphaShrink;
      }
    } else {
      downhill = 0;
      if (++uphill > kMaxUphill) {
        r.stop = Stop::Other;
        r.detail = "FIRE: no downhill step";
        break;
      }
      if (it >= kDelay) {
        dt = std::max(dt * kShrink, dt_min);
        alpha = kAlphaStart;
      }
      for (std::size_t i = 0; i < n; ++i) {
        u[i] -= 0.5 * dt * v[i];
        v[i] = 0.0;
      }
    }
    for (std::size_t i = 0; i < n; ++i) v[i] -= dt * grad[i];
    const double v_norm = std::sqrt(exact_sum_squares(comm, v.data(), n));
    const double f_norm = std::sqrt(exact_sum_squares(comm, grad.data(), n));
    const double mix = f_norm > 0 ? alpha * v_norm / f_norm : 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      v[i] = (1.0 - alpha) * v[i] - mix * grad[i];
      u[i] += dt * v[i];
    }
    r.energy = objective.evaluate(u.data(), grad.data());
    ++r.evaluations;
  }
  return r;
}

}  // namespace pardem::minimize
