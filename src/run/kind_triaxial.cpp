// Phase kind "triaxial": the axial strain (along `axis`) follows a prescribed path to
// axial_strain, at axial_rate or in `duration`, while the lateral stresses are held by the servo:
// hold = "lateral": sigma of each lateral axis = pressure (the triaxial test at constant
// confining stress); hold = "mean": p = tr(sigma) / 3 = pressure with equal lateral strains (the
// constant-p deviatoric test). Loading, unloading and cycles are phases in a row (strain_from =
// "test" continues the element test's strain; "phase" starts a new one here).
#include <cmath>

#include "pardem/core/log.hpp"
#include "pardem/run/phase_kind.hpp"
#include "servo_box.hpp"

namespace pardem {
namespace {

using namespace io::schema;

int axis_of(const io::PhaseSpec& ps) {
  const std::string a = ps.text("axis");
  return a == "x" ? 0 : (a == "y" ? 1 : 2);
}

void check(io::PhaseChecks& c, io::PhaseSpec& p) {
  c.exactly_one("axial_rate", "duration");
  check_servo_keys(c, p);
}

std::vector<io::PhaseKey> keys() {
  std::vector<io::PhaseKey> k = {
      {"axis", Type::String, kAny, Need::Optional, "\"z\"", Extra::Choice, "x y z"},
      {"pressure", Type::Float, kPositive, Need::Required},
      {"hold", Type::String, kAny, Need::Optional, "\"lateral\"", Extra::Choice, "lateral mean"},
      // engineering strain of the axis at the end, compression positive (relative to strain_from)
      {"axial_strain", Type::Float, R('(', -1, 1, ')'), Need::Required},
      // exactly one of axial_rate and duration (check)
      {"axial_rate", Type::Float, kPositive, Need::Optional},
      {"duration", Type::Float, kPositive, Need::Optional},
      {"strain_from", Type::String, kAny, Need::Optional, "\"phase\"", Extra::Choice, "phase test"},
  };
  for (const auto& row : servo_keys()) k.push_back(row);
  return k;
}

class Triaxial : public PhaseKind {
 public:
  const io::PhaseKindInfo& info() const override {
    static const io::PhaseKindInfo i{"triaxial", keys(), check};
    return i;
  }
  bool starts_test(const io::PhaseSpec& ps) const override { return ps.text("strain_from") == "phase"; }

  void plan(PlanContext& c, PhasePlan& p) const override {
    const io::PhaseSpec& ps = p.spec;
    const int ax = axis_of(ps);
    servo_reference(c, p, starts_test(ps));
    // (a restart inside the phase plans from the box where the phase began: the same numbers)
    const double eps_begin = 1.0 - p.box_begin[ax] / c.reference[ax];
    const double eps_end = ps.number("axial_strain");
    const double duration =
        ps.has("duration") ? ps.number("duration") : std::fabs(eps_end - eps_begin) / ps.number("axial_rate");
    p.steps = std::max<std::int64_t>(1, steps_for(duration, c.derived.dt));
    p.box_end = p.box_begin;
    p.box_end[ax] = c.reference[ax] * (1.0 - eps_end);
    p.box_end_known = false;  // the lateral lengths are the servo's
    p.box_min = p.box_begin * (1.0 - ps.number("strain_limit"));
    p.box_min[ax] = std::min(p.box_begin[ax], p.box_end[ax]);
    p.cycle.L0 = c.reference;  // (the strain reference of the axial path)
  }

  std::unique_ptr<BoxDriver> driver(const PhasePlan& p, const DriverStart& s) const override {
    const io::PhaseSpec& ps = p.spec;
    const int ax = axis_of(ps);
    const double pressure = ps.number("pressure");
    ServoSettings set = servo_settings(ps, s.job, s.derived.r_mean, pressure);
    set.reference = s.strain_reference;
    StrainAxis& axial = set.strain[ax];
    axial.used = true;
    axial.eps_begin = 1.0 - s.phase_box[ax] / s.strain_reference[ax];
    axial.eps_end = ps.number("axial_strain");
    axial.steps = p.steps;
    const std::int64_t ramp = steps_for(ps.number("ramp"), s.dt);
    if (ps.text("hold") == "mean") {
      ServoLoop loop;
      for (int a = 0; a < 3; ++a) {
        loop.weight[a] = 1.0 / 3.0;
        loop.moves[a] = a != ax;
      }
      loop.target_end = pressure;
      loop.ramp_steps = ramp;
      set.loops.push_back(loop);
    } else {
      for (int a = 0; a < 3; ++a) {
        if (a == ax) continue;
        set.loops.push_back(axis_loop(a, pressure, ramp));
      }
    }
    return std::make_unique<ServoBox>(set, s.phase_box, s.dt);
  }
  std::string describe(const PhasePlan& p) const override {
    const io::PhaseSpec& ps = p.spec;
    return format(" (axial %s to strain %.4g; %s stress %.6g%s)", ps.text("axis").c_str(), ps.number("axial_strain"),
                  ps.text("hold") == "mean" ? "mean" : "lateral", ps.number("pressure"), describe_servo(ps).c_str());
  }
};

}  // namespace

const PhaseKind& triaxial_kind() {
  static const Triaxial k;
  return k;
}

}  // namespace pardem
