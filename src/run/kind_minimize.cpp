// Phase kind "minimize": energy minimisation of the frictionless elastic energy in a fixed box
// (scaled affinely to volume_fraction first, if given); one step of the plan, time stands still.
// The minimisation itself: src/run/minimize_phase.cpp (docs/minimization.md).
#include "pardem/io/petsc_options.hpp"
#include "pardem/run/phase_kind.hpp"

namespace pardem {
namespace {

using namespace io::schema;

// petsc_options and solver_view are read by the TAO solvers; petsc_options is solver settings only.
void check(io::PhaseChecks& c, io::PhaseSpec& p) {
  const bool fire = p.text("solver") == "fire";
  if (c.given("petsc_options") && fire) c.report("petsc_options", "is read by the TAO solvers (lmvm, bncg) only; solver is 'fire'");
  if (c.given("solver_view") && fire && p.flag("solver_view"))
    c.report("solver_view", "is read by the TAO solvers (lmvm, bncg) only; solver is 'fire'");
  if (c.given("petsc_options") && c.valid("petsc_options"))
    for (const std::string& why : io::petsc_option_problems(p.text("petsc_options"))) c.report("petsc_options", why);
}

class Minimize : public PhaseKind {
 public:
  const io::PhaseKindInfo& info() const override {
    static const io::PhaseKindInfo i{
        "minimize",
        {
            // optional; the box is scaled affinely to it before the minimisation
            {"volume_fraction", Type::Float, R('(', 0, 0.95, ')'), Need::Optional},
            {"solver", Type::String, kAny, Need::Optional, "\"lmvm\"", Extra::Choice, "lmvm bncg fire"},
            {"force_tolerance", Type::Float, R('(', 0, 1, ')'), Need::Optional, "1e-10"},
            {"max_iterations", Type::Int, R('[', 1, kInf, ')'), Need::Optional, "100000"},
            {"energy_floor", Type::Float, kNonNegative, Need::Optional, "1e-20"},
            {"petsc_options", Type::String, kAny, Need::Optional, "\"\""},
            {"solver_view", Type::Bool, kAny, Need::Optional, "false"},
            // default: half the neighbor cutoff, r_max + skin / 2 (plan)
            {"migrate_distance", Type::Float, kPositive, Need::Optional},
        },
        check,
        /*creates_particles=*/false,
        /*frictionless=*/true};
    return i;
  }
  bool minimizes() const override { return true; }
  void plan(PlanContext& c, PhasePlan& p) const override {
    const io::PhaseSpec& ps = p.spec;
    const Vec3& L = p.box_begin;
    const double v_now = c.particle_volume / (L[0] * L[1] * L[2]);
    const double v = ps.number("volume_fraction");
    p.box_end = v > 0 ? Vec3(L * std::cbrt(v_now / v)) : L;
    p.steps = 1;
    const double m = ps.number("migrate_distance");
    p.migrate_distance = m > 0 ? m : c.derived.r_max + 0.5 * c.job.neighbors.skin;
  }
  std::unique_ptr<BoxDriver> driver(const PhasePlan& p, const DriverStart&) const override {
    return std::make_unique<FixedBox>(p.box_end);
  }
};

}  // namespace

const PhaseKind& minimize_kind() {
  static const Minimize k;
  return k;
}

}  // namespace pardem
