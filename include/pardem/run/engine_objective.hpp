#pragma once
// The DEM packing as a minimisation objective: the frictionless elastic energy sum kn delta^2 / 2
// over the engine's contacts, and its gradient (minus the contact forces), as functions of the
// displacements u of the owned particles from a reference (docs/minimization.md), in units of
// `scale` = 1 / sqrt(a bound of the stiffness) so that the solver sees a Hessian of norm <= 1. Ownership is
// frozen between set_reference() calls: the engine's ghost layers are grown by `margin`, and the
// objective asks for a new reference (a migration) once a particle has moved margin / 2.
// Velocities must be zero (stop_motion), so that dashpots and background damping add nothing.
#include <cstdint>
#include <vector>

#include "pardem/engine/engine.hpp"
#include "pardem/minimize/minimizer.hpp"

namespace pardem {

// Every velocity of the owned particles (full-step, half-step, predicted; translational and
// angular) set to zero.
void stop_motion(Engine& engine);

class EngineObjective : public minimize::Objective {
 public:
  EngineObjective(Engine& engine, double margin);
  // Collective: the present positions become the reference (u = 0); call after a migration.
  void set_reference();

  std::size_t n_owned() const override { return ref_.size(); }
  double evaluate(const double* u, double* gradient) override;  // collective
  // In the solver's units (u / scale): <f_n> scale, and a Hessian bound of 1.
  double force_scale() const override { return scale_ * force_scale_; }
  double stiffness_bound() const override { return 1.0; }
  bool wants_new_reference() const override { return max_displacement_ > 0.5 * margin_; }

  // Of the last evaluation: the energy, <f_n> (force units), contacts over all ranks, max
  // displacement (length) from the reference.
  double energy() const { return energy_; }
  double mean_fn() const { return force_scale_; }
  double scale() const { return scale_; }
  std::int64_t contacts() const { return contacts_; }
  double max_displacement() const { return max_displacement_; }

 private:
  void measure();  // energy, <f_n>, contacts of the last recorded evaluation (collective)

  Engine& engine_;
  double margin_;
  std::vector<FixedPos> ref_;
  std::vector<double> du_;
  double scale_ = 1, energy_ = 0, force_scale_ = 0, max_displacement_ = 0;
  std::int64_t contacts_ = 0;
};

}  // namespace pardem
