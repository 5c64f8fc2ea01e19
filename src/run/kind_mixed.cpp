// Phase kind "mixed": each axis its own control for `duration`: a stress target sigma_<axis>
// (the servo holds sigma_aa there, ramped over `ramp` from the stress at the phase start), or a
// strain target strain_<axis> (engineering, compression positive, reached linearly in time
// relative to strain_from), or neither (the length is held). Any combination: 3 stresses is a
// hydrostatic or true-triaxial stress state, 2 + 1 the triaxial test, 1 + 2 an oedometer
// (strain_x = strain_y = 0 with sigma_z).
#include <cmath>

#include "pardem/core/log.hpp"
#include "pardem/run/phase_kind.hpp"
#include "servo_box.hpp"

namespace pardem {
namespace {

using namespace io::schema;

const std::string kAxes = "xyz";
std::string sigma_key(int a) { return std::string("sigma_") + kAxes[a]; }
std::string strain_key(int a) { return std::string("strain_") + kAxes[a]; }

void check(io::PhaseChecks& c, io::PhaseSpec& p) {
  for (int a = 0; a < 3; ++a)
    if (c.given(sigma_key(a)) && c.given(strain_key(a)))
      c.report(strain_key(a), "axis " + kAxes.substr(a, 1) + " has a stress target (" + sigma_key(a) +
                                  ") and a strain target (" + strain_key(a) +
                                  "): an axis is either stress- or strain-controlled");
  bool stress = false;
  for (int a = 0; a < 3; ++a) stress = stress || c.given(sigma_key(a));
  if (!stress)
    for (const auto& row : servo_keys())
      if (c.given(row.key)) c.report(row.key, "is for a stress-controlled axis (this phase has no sigma_x, sigma_y or sigma_z)");
  check_servo_keys(c, p);
}

std::vector<io::PhaseKey> keys() {
  std::vector<io::PhaseKey> k;
  static const char* const names[] = {"sigma_x", "sigma_y", "sigma_z", "strain_x", "strain_y", "strain_z"};
  for (int a = 0; a < 3; ++a) k.push_back({names[a], Type::Float, kPositive, Need::Optional});
  for (int a = 0; a < 3; ++a) k.push_back({names[3 + a], Type::Float, R('(', -1, 1, ')'), Need::Optional});
  k.push_back({"duration", Type::Float, kPositive, Need::Required});
  k.push_back({"strain_from", Type::String, kAny, Need::Optional, "\"phase\"", Extra::Choice, "phase test"});
  for (const auto& row : servo_keys()) k.push_back(row);
  return k;
}

class Mixed : public PhaseKind {
 public:
  const io::PhaseKindInfo& info() const override {
    static const io::PhaseKindInfo i{"mixed", keys(), check};
    return i;
  }
  bool starts_test(const io::PhaseSpec& ps) const override { return ps.text("strain_from") == "phase"; }

  void plan(PlanContext& c, PhasePlan& p) const override {
    const io::PhaseSpec& ps = p.spec;
    servo_reference(c, p, starts_test(ps));
    p.steps = steps_for(ps.number("duration"), c.derived.dt);
    p.box_end = p.box_begin;
    p.box_min = p.box_begin;
    for (int a = 0; a < 3; ++a) {
      if (ps.has(sigma_key(a))) {
        p.box_end_known = false;
        p.box_min[a] = p.box_begin[a] * (1.0 - ps.number("strain_limit"));
      } else if (ps.has(strain_key(a))) {
        p.box_end[a] = c.reference[a] * (1.0 - ps.number(strain_key(a)));
      }
    }
  }

  std::unique_ptr<BoxDriver> driver(const PhasePlan& p, const DriverStart& s) const override {
    const io::PhaseSpec& ps = p.spec;
    double scale = 0;
    for (int a = 0; a < 3; ++a) scale = std::max(scale, ps.number(sigma_key(a)));
    ServoSettings set = servo_settings(ps, s.job, s.derived.r_mean, scale);
    set.reference = s.strain_reference;
    for (int a = 0; a < 3; ++a) {
      if (ps.has(sigma_key(a))) {
        set.loops.push_back(axis_loop(a, ps.number(sigma_key(a)), steps_for(ps.number("ramp"), s.dt)));
        continue;
      }
      StrainAxis& x = set.strain[a];
      x.used = true;
      x.eps_begin = 1.0 - s.phase_box[a] / s.strain_reference[a];
      x.eps_end = ps.has(strain_key(a)) ? ps.number(strain_key(a)) : x.eps_begin;
      x.steps = p.steps;
    }
    return std::make_unique<ServoBox>(set, s.phase_box, s.dt);
  }
  std::string describe(const PhasePlan& p) const override {
    std::string axes;
    for (int a = 0; a < 3; ++a) {
      const io::PhaseSpec& ps = p.spec;
      axes += format("%s%c: %s", a ? ", " : " (", kAxes[a],
                     ps.has(sigma_key(a))    ? format("stress %.6g", ps.number(sigma_key(a))).c_str()
                     : ps.has(strain_key(a)) ? format("strain %.4g", ps.number(strain_key(a))).c_str()
                                             : "held");
    }
    return axes + describe_servo(p.spec) + ")";
  }
};

}  // namespace

const PhaseKind& mixed_kind() {
  static const Mixed k;
  return k;
}

}  // namespace pardem
