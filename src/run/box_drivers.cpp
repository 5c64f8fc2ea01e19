// The box drivers of today's phases (one class each) and the one place that picks them.
#include <algorithm>

#include "pardem/run/box_driver.hpp"

namespace pardem {

namespace {

// Gas and relax phases: the box stays as it is.
class FixedBox : public BoxDriver {
 public:
  explicit FixedBox(const Vec3& L) : L_(L) {}
  BoxTarget at(std::int64_t, const Engine&) const override { return {L_, Vec3::Zero(), NAN}; }

 private:
  Vec3 L_;
};

// Isotropic phases: the half-cosine ramp from L0 to the planned box in `duration`.
class HalfCosineBox : public BoxDriver {
 public:
  HalfCosineBox(const Vec3& L0, const Vec3& L1, double duration, double dt)
      : L0_(L0), L1_(L1), duration_(duration), dt_(dt) {}
  BoxTarget at(std::int64_t kk, const Engine&) const override {
    const double t = static_cast<double>(kk) * dt_;
    return {half_cosine_lengths(L0_, L1_, t, duration_), half_cosine_rate(L0_, L1_, t, duration_), NAN};
  }

 private:
  Vec3 L0_, L1_;
  double duration_, dt_;
};

// Deform phases: the element-test cycle L(tau) from tau_begin to tau_end.
class CycleBox : public BoxDriver {
 public:
  CycleBox(const CosineCycle& cycle, double tau_begin, double tau_end, double dt)
      : cycle_(cycle), tau_begin_(tau_begin), tau_end_(tau_end), dt_(dt) {}
  double tau(std::int64_t kk) const override {
    return std::min(tau_begin_ + static_cast<double>(kk) * dt_ / cycle_.period, tau_end_);
  }
  BoxTarget at(std::int64_t kk, const Engine&) const override {
    const double t = tau(kk);
    return {cycle_.lengths(t), cycle_.strain_rate(t), t};
  }

 private:
  CosineCycle cycle_;
  double tau_begin_, tau_end_, dt_;
};

}  // namespace

std::unique_ptr<BoxDriver> make_box_driver(const PhasePlan& plan, const Vec3& L0, const Vec3& strain_reference,
                                           double dt) {
  const io::PhaseSpec& ps = plan.spec;
  switch (ps.kind) {
    case io::PhaseKind::Gas:
    case io::PhaseKind::Relax:
      return std::make_unique<FixedBox>(L0);
    case io::PhaseKind::Minimize:
      return std::make_unique<FixedBox>(plan.box_end);
    case io::PhaseKind::Isotropic:
      return std::make_unique<HalfCosineBox>(L0, plan.box_end, ps.duration, dt);
    case io::PhaseKind::Deform: {
      CosineCycle cycle = plan.cycle;
      cycle.L0 = strain_reference;
      return std::make_unique<CycleBox>(cycle, ps.tau_begin, ps.tau_end, dt);
    }
  }
  return nullptr;
}

}  // namespace pardem
