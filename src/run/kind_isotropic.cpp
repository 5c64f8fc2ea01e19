// Phase kind "isotropic": to a volume_fraction, the half-cosine ramp of the box in `duration`; or
// to a pressure, the stress servo on all three axes (sigma_xx = sigma_yy = sigma_zz = pressure),
// ending when the stresses are within pressure_tolerance and E_kin / E_el < kinetic_ratio (at a
// row), or after `duration` at most.
#include "pardem/core/log.hpp"
#include "pardem/run/phase_kind.hpp"
#include "servo_box.hpp"

namespace pardem {
namespace {

using namespace io::schema;

class HalfCosineBox : public BoxDriver {
 public:
  HalfCosineBox(const Vec3& L0, const Vec3& L1, double duration, double dt)
      : L0_(L0), L1_(L1), duration_(duration), dt_(dt) {}
  BoxTarget at(std::int64_t kk, Engine&) override {
    const double t = static_cast<double>(kk) * dt_;
    return {half_cosine_lengths(L0_, L1_, t, duration_), half_cosine_rate(L0_, L1_, t, duration_), NAN};
  }

 private:
  Vec3 L0_, L1_;
  double duration_, dt_;
};

const char* const kPressureKeys[] = {"pressure_tolerance", "kinetic_ratio", "gain", "max_strain_rate", "strain_limit",
                                     "ramp"};

void check(io::PhaseChecks& c, io::PhaseSpec& p) {
  c.exactly_one("volume_fraction", "pressure");
  if (c.given("volume_fraction"))
    for (const char* key : kPressureKeys)
      if (c.given(key)) c.report(key, "is for a target 'pressure' (this phase has volume_fraction)");
  check_servo_keys(c, p);
}

std::vector<io::PhaseKey> keys() {
  std::vector<io::PhaseKey> k = {
      // exactly one of volume_fraction and pressure (check)
      {"volume_fraction", Type::Float, R('(', 0, 0.95, ')'), Need::Optional},
      {"pressure", Type::Float, kPositive, Need::Optional},
      {"duration", Type::Float, kPositive, Need::Required},  // pressure: at most
      {"pressure_tolerance", Type::Float, R('(', 0, 1, ')'), Need::Optional, "1e-3"},
      {"kinetic_ratio", Type::Float, kNonNegative, Need::Optional, "1e-5"},
  };
  for (const auto& row : servo_keys()) k.push_back(row);
  return k;
}

class Isotropic : public PhaseKind {
 public:
  const io::PhaseKindInfo& info() const override {
    static const io::PhaseKindInfo i{"isotropic", keys(), check};
    return i;
  }
  void plan(PlanContext& c, PhasePlan& p) const override {
    const io::PhaseSpec& ps = p.spec;
    const Vec3& L = p.box_begin;
    p.steps = steps_for(ps.number("duration"), c.derived.dt);
    if (ps.has("pressure")) {  // where the servo stops is known when it does
      p.box_end = L;
      p.box_end_known = false;
      p.box_min = L * (1.0 - ps.number("strain_limit"));
      return;
    }
    // The volume fraction scales as 1/V: the current one is known from the initial plan.
    const double v_now = c.particle_volume / (L[0] * L[1] * L[2]);
    p.box_end = L * std::cbrt(v_now / ps.number("volume_fraction"));
  }
  std::unique_ptr<BoxDriver> driver(const PhasePlan& p, const DriverStart& s) const override {
    const io::PhaseSpec& ps = p.spec;
    if (!ps.has("pressure")) return std::make_unique<HalfCosineBox>(s.phase_box, p.box_end, ps.number("duration"), s.dt);
    const double pressure = ps.number("pressure");
    ServoSettings set = servo_settings(ps, s.job, s.derived.r_mean, pressure);
    for (int a = 0; a < 3; ++a) {
      set.loops.push_back(axis_loop(a, pressure, steps_for(ps.number("ramp"), s.dt)));
    }
    set.tolerance = ps.number("pressure_tolerance");
    set.kinetic_ratio = ps.number("kinetic_ratio");
    return std::make_unique<ServoBox>(set, s.phase_box, s.dt);
  }
  std::string describe(const PhasePlan& p) const override {
    if (!p.spec.has("pressure")) return "";
    return format(" (servo: to pressure %.6g, tolerance %.3g, E_kin/E_el < %.3g%s)", p.spec.number("pressure"),
                  p.spec.number("pressure_tolerance"), p.spec.number("kinetic_ratio"), describe_servo(p.spec).c_str());
  }
};

}  // namespace

const PhaseKind& isotropic_kind() {
  static const Isotropic k;
  return k;
}

}  // namespace pardem
