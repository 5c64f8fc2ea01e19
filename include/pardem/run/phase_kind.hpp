#pragma once
// A phase kind, as one object: its keys and their rules (io::PhaseKindInfo), its plan (the box at
// its end, its step count, its smallest box), its box driver (with its stop test and its state),
// and what the run does around it. A kind is one file, src/run/kind_<name>.cpp, plus its name in
// the list of src/run/phase_kinds.cpp (docs/architecture.md, "Where new things go").
#include <memory>
#include <string>
#include <vector>

#include "pardem/io/job.hpp"
#include "pardem/io/phase_kind.hpp"
#include "pardem/run/box_driver.hpp"
#include "pardem/run/plan.hpp"

namespace pardem {

// What planning a phase knows. `reference` and `have_reference` are the element test's box at
// tau = 0, carried from phase to phase (a phase that starts a test sets them).
struct PlanContext {
  const io::Job& job;
  const Derived& derived;
  double particle_volume;
  bool resumed_inside;  // a restart continues this phase after its first step
  Vec3 reference;
  bool have_reference;
};

// How a phase's driver starts.
struct DriverStart {
  Vec3 phase_box;         // the box when the phase began
  Vec3 strain_reference;  // the element test's box at tau = 0
  double dt;
  const Derived& derived;
  const io::Job& job;
};

class PhaseKind {
 public:
  virtual ~PhaseKind() = default;
  virtual const io::PhaseKindInfo& info() const = 0;
  const std::string& name() const { return info().name; }
  // From p.box_begin (the box at which the phase begins): p.box_end, p.steps, p.box_min and
  // what else the kind plans (throws JobError naming the key when the plan is impossible).
  virtual void plan(PlanContext& c, PhasePlan& p) const = 0;
  virtual std::unique_ptr<BoxDriver> driver(const PhasePlan& p, const DriverStart& s) const = 0;
  // The strain reference becomes the box at the phase's first step (a new element test).
  virtual bool starts_test(const io::PhaseSpec&) const { return false; }
  // tau is defined: polar distributions at output.polar_tau, the inertial number is tracked.
  virtual bool has_tau() const { return false; }
  // Energy minimisation instead of time steps (src/run/minimize_phase.cpp).
  virtual bool minimizes() const { return false; }
  // The start-up report's words on the phase, after its steps and boxes.
  virtual std::string describe(const PhasePlan&) const { return ""; }
};

const std::vector<const PhaseKind*>& phase_kinds();  // in the order of docs/job-file.md
const io::PhaseKindTable& phase_kind_table();        // their io side, for load_job
const PhaseKind& phase_kind(const std::string& name);  // a registered name (load_job checked it)

// io::load_job with the registered kinds.
io::Job load_job(const std::string& path, const std::vector<std::string>& overrides = {});

}  // namespace pardem
