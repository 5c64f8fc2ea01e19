// Phase kind "relax": the box stays; the phase ends when E_kin / E_elastic < kinetic_ratio and
// the mean unbalanced force < unbalanced_force (each 0 = not used) at a row, or after `duration`.
#include "pardem/core/log.hpp"
#include "pardem/run/phase_kind.hpp"

namespace pardem {
namespace {

using namespace io::schema;

class RelaxBox : public FixedBox {
 public:
  RelaxBox(const Vec3& L, double kinetic_ratio, double unbalanced)
      : FixedBox(L), kinetic_ratio_(kinetic_ratio), unbalanced_(unbalanced) {}
  bool done(const GlobalQuantities& g, const Engine& e, std::string& why) override {
    if (!criteria()) return false;
    const double ratio = (g.e_kin + g.e_kin_rot) / g.e_el_normal;
    const bool met = (kinetic_ratio_ == 0 || ratio < kinetic_ratio_) && (unbalanced_ == 0 || g.mean_unbalanced < unbalanced_);
    if (met)
      why = format("relaxed at t = %.6g: E_kin/E_el = %.3g, unbalanced force %.3g", e.time(), ratio, g.mean_unbalanced);
    return met;
  }
  std::string unfinished() const override {
    return criteria() ? "reached its duration before the relaxation criteria" : "";
  }

 private:
  bool criteria() const { return kinetic_ratio_ > 0 || unbalanced_ > 0; }
  double kinetic_ratio_, unbalanced_;
};

class Relax : public PhaseKind {
 public:
  const io::PhaseKindInfo& info() const override {
    static const io::PhaseKindInfo i{"relax",
                                     {
                                         {"duration", Type::Float, kPositive, Need::Required},
                                         {"kinetic_ratio", Type::Float, kNonNegative, Need::Optional, "0.0"},
                                         {"unbalanced_force", Type::Float, kNonNegative, Need::Optional, "0.0"},
                                     }};
    return i;
  }
  void plan(PlanContext& c, PhasePlan& p) const override {
    p.box_end = p.box_begin;
    p.steps = steps_for(p.spec.number("duration"), c.derived.dt);
  }
  std::unique_ptr<BoxDriver> driver(const PhasePlan& p, const DriverStart& s) const override {
    return std::make_unique<RelaxBox>(s.phase_box, p.spec.number("kinetic_ratio"), p.spec.number("unbalanced_force"));
  }
};

}  // namespace

const PhaseKind& relax_kind() {
  static const Relax k;
  return k;
}

}  // namespace pardem
