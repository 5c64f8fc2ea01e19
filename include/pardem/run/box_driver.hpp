#pragma once
// The box of a phase at each of its steps. Each phase drives the box one way: a fixed box (gas,
// relax), a half-cosine ramp (isotropic), the cosine element-test cycle (deform). A new way (a
// stress servo that reads the engine's contact sums, a minimiser's fixed box) is a new class in
// its own file and one case in make_box_driver (src/run/box_drivers.cpp).
#include <cmath>
#include <cstdint>
#include <memory>

#include "pardem/engine/engine.hpp"
#include "pardem/run/plan.hpp"

namespace pardem {

struct BoxTarget {
  Vec3 lengths = Vec3::Ones();
  Vec3 strain_rate = Vec3::Zero();  // per axis, compression positive
  double tau = NAN;                 // of the element test (NaN outside deform phases)
};

class BoxDriver {
 public:
  virtual ~BoxDriver() = default;
  // The box after step kk (1-based) of the phase; `engine` is the state before that step.
  virtual BoxTarget at(std::int64_t kk, const Engine& engine) const = 0;
  // tau after kk steps of the phase (NaN if the phase is not an element test).
  virtual double tau(std::int64_t) const { return NAN; }
};

// The driver of phase `plan`, which began at box lengths L0; `strain_reference` is the box at
// tau = 0 of the element test.
std::unique_ptr<BoxDriver> make_box_driver(const PhasePlan& plan, const Vec3& L0, const Vec3& strain_reference,
                                           double dt);

}  // namespace pardem
