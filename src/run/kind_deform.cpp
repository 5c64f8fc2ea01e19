// Phase kind "deform": the element test, a diagonal strain path L_a(tau) of the cosine cycle
// (box/strain_path.hpp), tau = t / period from tau_begin to tau_end. tau_begin = 0 starts the test
// (the strain reference is the box there); a later phase continues the cycle.
#include <algorithm>

#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/run/phase_kind.hpp"

namespace pardem {
namespace {

using namespace io::schema;

class CycleBox : public BoxDriver {
 public:
  CycleBox(const CosineCycle& cycle, double tau_begin, double tau_end, double dt)
      : cycle_(cycle), tau_begin_(tau_begin), tau_end_(tau_end), dt_(dt) {}
  double tau(std::int64_t kk) const override {
    return std::min(tau_begin_ + static_cast<double>(kk) * dt_ / cycle_.period, tau_end_);
  }
  BoxTarget at(std::int64_t kk, Engine&) override {
    const double t = tau(kk);
    return {cycle_.lengths(t), cycle_.strain_rate(t), t};
  }
  double end_tau() const override { return tau_end_; }

 private:
  CosineCycle cycle_;
  double tau_begin_, tau_end_, dt_;
};

void check(io::PhaseChecks& c, io::PhaseSpec& p) {
  c.exactly_one("volume_fraction_max", "strain_amplitude");
  const double begin = p.number("tau_begin"), end = p.number("tau_end");
  if (c.given("tau_end") && c.valid("tau_end") && c.valid("tau_begin") && end <= begin)
    c.report("tau_end", "must be > tau_begin = " + format("%.15g", begin) + ", got " + format("%.15g", end));
  p.set_number("duration", (end - begin) * p.number("period"));
}

class Deform : public PhaseKind {
 public:
  const io::PhaseKindInfo& info() const override {
    static const io::PhaseKindInfo i{
        "deform",
        {
            {"direction", Type::Float3, kNonNegative, Need::Optional, "[0.0, 0.0, 1.0]", Extra::NotAllZero},
            // exactly one of volume_fraction_max and strain_amplitude (check)
            {"volume_fraction_max", Type::Float, R('(', 0, 0.95, ')'), Need::Optional},
            {"strain_amplitude", Type::Float, R('(', 0, 1, ')'), Need::Optional},
            {"period", Type::Float, kPositive, Need::Required},
            {"tau_begin", Type::Float, R('[', 0, 1, ')'), Need::Optional, "0.0"},
            {"tau_end", Type::Float, R('(', 0, 1, ']'), Need::Required},  // and > tau_begin (check)
        },
        check};
    return i;
  }
  bool starts_test(const io::PhaseSpec& ps) const override { return ps.number("tau_begin") == 0.0; }
  bool has_tau() const override { return true; }

  void plan(PlanContext& c, PhasePlan& p) const override {
    const io::PhaseSpec& ps = p.spec;
    const double tau_begin = ps.number("tau_begin"), tau_end = ps.number("tau_end"), period = ps.number("period");
    if (tau_begin == 0.0 && !c.resumed_inside) {
      c.reference = p.box_begin;
      c.have_reference = true;
    } else if (!c.have_reference) {
      throw JobError(format("%s: phase '%s' starts at tau_begin = %g but no earlier deform phase starts the cycle at "
                            "tau = 0 (the reference box is unknown)",
                            c.job.locate("phase." + ps.name + ".tau_begin").c_str(), ps.name.c_str(), tau_begin));
    }
    p.cycle.L0 = c.reference;
    p.cycle.period = period;
    const auto d = ps.triple("direction");
    const Vec3 wgt(d[0], d[1], d[2]);
    double amp = ps.number("strain_amplitude");
    if (const double vmax = ps.number("volume_fraction_max"); vmax > 0) {
      const double v0 = c.particle_volume / c.reference.prod();
      if (!(vmax > v0))
        throw JobError(format("%s: volume_fraction_max = %g must exceed the volume fraction at tau = 0 (%.4g)",
                              c.job.locate("phase." + ps.name + ".volume_fraction_max").c_str(), vmax, v0));
      amp = amplitude_for_volume_ratio(wgt, v0 / vmax);
    }
    p.cycle.e = amp * wgt;
    p.box_begin = p.cycle.lengths(tau_begin);
    p.box_end = p.cycle.lengths(tau_end);
    p.steps = steps_for((tau_end - tau_begin) * period, c.derived.dt);
    p.box_min = p.box_begin.cwiseMin(p.box_end);
    if (tau_begin < 0.5 && tau_end > 0.5) p.box_min = p.box_min.cwiseMin(p.cycle.lengths(0.5));
  }
  std::unique_ptr<BoxDriver> driver(const PhasePlan& p, const DriverStart& s) const override {
    CosineCycle cycle = p.cycle;
    cycle.L0 = s.strain_reference;
    return std::make_unique<CycleBox>(cycle, p.spec.number("tau_begin"), p.spec.number("tau_end"), s.dt);
  }
  std::string describe(const PhasePlan& p) const override {
    return format(", tau %.3g -> %.3g, period %.6g", p.spec.number("tau_begin"), p.spec.number("tau_end"),
                  p.spec.number("period"));
  }
};

}  // namespace

const PhaseKind& deform_kind() {
  static const Deform k;
  return k;
}

}  // namespace pardem
