#pragma once
// What a job implies before anything runs (the derived physics, the phases' boxes and step
// counts), and where the run stands while it runs (RunProgress: what a checkpoint stores besides
// the engine's state).
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "pardem/box/strain_path.hpp"
#include "pardem/contact/linear_spring_dashpot.hpp"
#include "pardem/engine/engine.hpp"
#include "pardem/io/job.hpp"

namespace pardem {

class PhaseKind;

struct PhasePlan {
  io::PhaseSpec spec;
  const PhaseKind* kind = nullptr;  // the registered kind of spec.kind
  bool box_end_known = true;        // false: a stress-controlled phase ends where the stresses say
  double migrate_distance = 0;  // minimize: the phase's migrate_distance, or its default
  Vec3 box_begin, box_end, box_min;
  std::int64_t steps = 0;
  CosineCycle cycle;  // deform phases
};

struct Derived {
  double r_min = 0, r_mean = 0, r_max = 0;
  contact::PairTiming smallest, mean, largest;  // normal law, pairs (r, r)
  contact::PairTiming tangential_smallest;
  double tc_min = 0, dt = 0, dt_bound = 0;
  double m_min = 0;
  double largest_overlap = 0;  // Hertz-Mindlin: delta_max / r_min of the smallest pair's design impact
  KernelChoice kernel;
};

// Where the run stands, in the parts that its owners update; the Checkpointer stores all of it
// (io::RunState) and restore_progress() reads it back.
// How this run began (initial_state, restore_progress: set once).
struct ResumePoint {
  bool from_checkpoint = false;  // the particles came from a checkpoint (restart or branch)
  bool resuming = false;         // a restart: continue phase `phase` at its step `step`
  size_t phase = 0;
  std::int64_t step = 0;
  double dt = 0.0;  // of the checkpoint (a restart must keep it)
};

// The phase loop's (run/phases.cpp) and its box driver's.
struct PhasePosition {
  size_t phase = 0;            // the phase being run (for an emergency checkpoint) ...
  std::int64_t step = 0;       // ... and its steps done at the start of the current step
  Vec3 box = Vec3::Ones();     // the box when the current phase began
  Vec3 strain_rate = Vec3::Zero();
  double tau = NAN;                  // tau after the last step done (or at the end of the last phase)
  std::vector<double> driver_state;  // the box driver's state read from a checkpoint (a servo's)
};

// The element test (the phases that start one, PhaseKind::starts_test, and those with a tau).
struct ElementTest {
  Vec3 reference = Vec3::Ones();  // the strain reference: the box where the test began
  bool started = false;
  double max_inertial = 0.0;  // over the phases with a tau
};

// The polar outputs' counters (Outputs).
struct PolarCounters {
  int index = 0;
  double last_tau = NAN;  // tau of the last polar output (no duplicate at a phase boundary)
};

struct RunProgress {
  ResumePoint resume;
  PhasePosition at;
  ElementTest test;
  PolarCounters polar;
  std::array<std::uint64_t, 4> rng{};  // the gas phase's random numbers
  std::int64_t steps_done = 0;
  std::string run_id;  // written into checkpoints and the time series (run/output_folder.hpp)
};

// Global sizes of the particles (exact sums: the plan must not depend on the rank count).
struct ParticleTotals {
  std::int64_t count = 0;
  double r_min = 0, r_max = 0, r_mean = 0;
  double volume = 0;  // sum of particle volumes
};

// Steps of a phase of `duration` (the last may end after it).
inline std::int64_t steps_for(double duration, double dt) {
  return static_cast<std::int64_t>(std::ceil(duration / dt - 1e-9));
}

// Validates the job's physics (throws JobError naming the key) and derives dt, tc, the kernel.
Derived derive_physics(const io::Job& job, const ParticleTotals& totals, bool force_general_kernel);
EngineConfig engine_config(const io::Job& job, const Derived& d);

// The boxes and step counts of the phases, from the box `progress.at.box` at which the
// phase `progress.resume.phase` begins (earlier phases are done: no steps, box `current`).
std::vector<PhasePlan> plan_phases(const io::Job& job, const Derived& d, const RunProgress& progress,
                                   double particle_volume, const Vec3& current);

// The decomposition the job asks for on `size` ranks, checked against the smallest box of the
// plan (JobError naming the key otherwise).
std::unique_ptr<Decomposition> job_decomposition(const io::Job& job, const std::vector<PhasePlan>& plan,
                                                 const Vec3& box, double cutoff, const Comm& comm);

// After a phase whose end box was not known (a stress servo's): the later phases, planned again
// from the box they begin at, still fit the decomposition `dec` (throws Error otherwise).
void check_plan_fits(const io::Job& job, const std::vector<PhasePlan>& plan, const Vec3& box, double cutoff,
                     const Decomposition& dec);

}  // namespace pardem
