#pragma once
// The box of a phase at each of its steps, and when the phase is done. Each phase kind drives the
// box its way: a fixed box (gas, relax), a half-cosine ramp (isotropic), the cosine element-test
// cycle (deform), a stress servo that reads the engine's contact stress (isotropic to a pressure,
// triaxial). A driver is made by its kind (run/phase_kind.hpp) for one phase.
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "pardem/analysis/global_quantities.hpp"
#include "pardem/engine/engine.hpp"

namespace pardem {

struct BoxTarget {
  Vec3 lengths = Vec3::Ones();
  Vec3 strain_rate = Vec3::Zero();  // per axis, compression positive
  double tau = NAN;                 // of the element test (NaN outside deform phases)
};

// Per axis: what the box follows. Strain: a prescribed path; stress: the servo's target.
struct AxisControl {
  std::array<bool, 3> stress{false, false, false};
  Vec3 target = Vec3::Constant(NAN);    // sigma_aa the servo aims at (NaN on strain axes)
  Vec3 measured = Vec3::Constant(NAN);  // the contact stress it read (the step before)
};

class BoxDriver {
 public:
  virtual ~BoxDriver() = default;
  // Before the phase's first step, or its first after a restart (collective; the state of a
  // servo is restored by then).
  virtual void begin(Engine&) {}
  // The box after step kk (1-based) of the phase; `engine` is the state before that step.
  virtual BoxTarget at(std::int64_t kk, Engine& engine) = 0;
  // tau after kk steps of the phase (NaN if the phase is not an element test), and at its end.
  virtual double tau(std::int64_t) const { return NAN; }
  virtual double end_tau() const { return NAN; }
  // At a time-series row (collective; `g` is this step's): true ends the phase here, and `why`
  // says so.
  virtual bool done(const GlobalQuantities&, const Engine&, std::string&) { return false; }
  // Said when the phase used all its steps without done() (a criterion that was not met).
  virtual std::string unfinished() const { return ""; }
  // After the phase's last step (collective).
  virtual void end(Engine&) {}
  // What the time series shows of the control (axes under stress control, targets, readings).
  virtual AxisControl control() const { return {}; }
  // The driver's own state, for a checkpoint in the middle of its phase (and back; restore comes
  // before begin()).
  virtual std::vector<double> state(const Engine&) const { return {}; }
  virtual void restore(const std::vector<double>&) {}
};

// Gas and relax phases, and a minimiser's box: the box stays as it is.
class FixedBox : public BoxDriver {
 public:
  explicit FixedBox(const Vec3& L) : L_(L) {}
  BoxTarget at(std::int64_t, Engine&) override { return {L_, Vec3::Zero(), NAN}; }

 private:
  Vec3 L_;
};

}  // namespace pardem
