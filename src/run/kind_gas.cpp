// Phase kind "gas": N random non-overlapping spheres at a volume fraction with random velocities
// (run/initial_state.cpp creates them), then `duration` at constant volume. The first phase only.
#include "pardem/run/phase_kind.hpp"

namespace pardem {
namespace {

using namespace io::schema;

class Gas : public PhaseKind {
 public:
  const io::PhaseKindInfo& info() const override {
    static const io::PhaseKindInfo i{"gas",
                                     {
                                         {"volume_fraction", Type::Float, R('(', 0, 0.5, ']'), Need::Required},
                                         {"velocity", Type::Float, kNonNegative, Need::Optional, "0.0"},
                                         {"duration", Type::Float, kNonNegative, Need::Required},
                                     },
                                     nullptr,
                                     /*creates_particles=*/true};
    return i;
  }
  void plan(PlanContext& c, PhasePlan& p) const override {
    p.box_end = p.box_begin;
    p.steps = steps_for(p.spec.number("duration"), c.derived.dt);
  }
  std::unique_ptr<BoxDriver> driver(const PhasePlan&, const DriverStart& s) const override {
    return std::make_unique<FixedBox>(s.phase_box);
  }
};

}  // namespace

const PhaseKind& gas_kind() {
  static const Gas k;
  return k;
}

}  // namespace pardem
