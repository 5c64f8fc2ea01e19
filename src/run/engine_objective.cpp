// The engine's frictionless elastic energy and forces as a minimize::Objective.
#include "pardem/run/engine_objective.hpp"

#include <algorithm>
#include <cmath>

#include "pardem/core/exact_sum.hpp"

namespace pardem {

void stop_motion(Engine& engine) {
  ParticleStore& s = engine.store();
  for (Index i = 0; i < s.n_owned; ++i) {
    s.v[i] = s.vh[i] = s.vp[i] = Vec3::Zero();
    s.w[i] = s.wh[i] = s.wp[i] = Vec3::Zero();
  }
}

EngineObjective::EngineObjective(Engine& engine, double margin) : engine_(engine), margin_(margin) {
  engine_.evaluate_forces(true);
  // The stiffness matrix of linear springs has eigenvalues below 2 kn z_max (z_max contacts of
  // one particle; 2 more for contacts that form). The solver's unknowns are u / scale_ with
  // scale_ = 1 / sqrt(that bound): their Hessian is at most 1, so a unit step of a gradient
  // method is a stable one (TAO's first trial step, FIRE's time step).
  const std::vector<int>& z = engine_.tally().contacts_of_owned();
  const std::int64_t local = z.empty() ? 0 : *std::max_element(z.begin(), z.end());
  const std::int64_t zmax = engine_.comm().max(local);
  scale_ = 1.0 / std::sqrt(2.0 * engine_.config().law.kn * static_cast<double>(std::max<std::int64_t>(zmax + 2, 6)));
  set_reference();
}

void EngineObjective::set_reference() {
  const ParticleStore& s = engine_.store();
  ref_.assign(s.pos.begin(), s.pos.begin() + s.n_owned);
  du_.assign(3 * ref_.size(), 0.0);
  engine_.evaluate_forces(true);
  measure();
  max_displacement_ = 0;
}

double EngineObjective::evaluate(const double* u, double* gradient) {
  ParticleStore& s = engine_.store();
  double local = 0;
  for (size_t i = 0; i < ref_.size(); ++i) {
    s.pos[static_cast<Index>(i)] = ref_[i];
    double d2 = 0;
    for (int a = 0; a < 3; ++a) {
      du_[3 * i + a] = scale_ * u[3 * i + a];
      d2 += du_[3 * i + a] * du_[3 * i + a];
    }
    local = std::max(local, d2);
  }
  engine_.displace_owned(du_);
  max_displacement_ = std::sqrt(engine_.comm().max(local));
  engine_.refresh();
  engine_.evaluate_forces(true);
  measure();
  for (size_t i = 0; i < ref_.size(); ++i)
    for (int a = 0; a < 3; ++a) gradient[3 * i + a] = -scale_ * s.force(static_cast<Index>(i))[a];
  return energy_;
}

void EngineObjective::measure() {
  // (each contact once: by the rank owning its lo particle; the tally's exact sums)
  const ContactTally& tally = engine_.tally();
  std::vector<ExactAccumulator> acc = {tally.sums()[ContactTally::kElasticNormal], tally.sums()[ContactTally::kSumFn]};
  engine_.comm().sum_inplace(acc);
  contacts_ = engine_.comm().sum(tally.contacts());
  energy_ = acc[0].value();
  force_scale_ = contacts_ > 0 ? acc[1].value() / static_cast<double>(contacts_) : 0.0;
}

}  // namespace pardem
