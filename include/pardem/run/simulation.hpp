#pragma once
// A job run: the Engine (one rank's DEM state), driven through the phases of the job by their
// box drivers, with the Outputs schedule and the Checkpointer. Nothing else depends on this
// module.
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "pardem/analysis/global_quantities.hpp"
#include "pardem/engine/engine.hpp"
#include "pardem/io/checkpoint.hpp"
#include "pardem/io/job.hpp"
#include "pardem/parallel/comm.hpp"
#include "pardem/run/box_driver.hpp"
#include "pardem/run/checkpointer.hpp"
#include "pardem/run/output_folder.hpp"
#include "pardem/run/outputs.hpp"
#include "pardem/run/plan.hpp"

namespace pardem {

struct RunOptions {
  std::string restart;      // a checkpoint to continue (--restart FILE)
  std::string output_dir;   // empty: the job's
  bool write_files = true;  // false: no time series (tests)
  bool quiet = false;       // no progress or start-up report
  bool force_general_kernel = false;
  bool claim_folder = false;  // lock the output directory, check and record its run (a real run)
  bool overwrite = false;     // --overwrite: a fresh run may replace another run's outputs
};

// How a minimize phase ended (src/run/minimize_phase.cpp; also in minimize-<phase>.json).
struct MinimizeReport {
  std::string phase, solver, stop;  // stop: minimize::stop_name
  long iterations = 0, evaluations = 0, solves = 0;
  double residual = 0, energy = 0, mean_fn = 0, seconds = 0;
};

class Simulation {
 public:
  // Validates the job's physics (throws JobError naming the key) and creates the initial state.
  Simulation(const Comm& comm, io::Job job, RunOptions options = {});
  ~Simulation();

  const Derived& derived() const { return derived_; }
  const std::vector<PhasePlan>& plan() const { return plan_; }
  std::vector<std::string> describe() const;  // the start-up report / --check output

  void run();  // every phase, with output

  // Lower-level control, used by tests.
  void step(const Vec3& next_box, bool record);  // one time step; the box changes affinely
  void evaluate_forces(bool record) { engine_->evaluate_forces(record); }
  GlobalQuantities measure() const;  // from the last recorded evaluation
  PolarDistribution measure_polar() const;
  std::vector<ParticleState> gather_state() const { return pardem::gather_state(*engine_); }

  const std::vector<MinimizeReport>& minimizations() const { return minimizations_; }

  Engine& engine() { return *engine_; }
  const Engine& engine() const { return *engine_; }
  const Box& box() const { return engine_->box(); }
  const ParticleStore& store() const { return engine_->store(); }
  const PairList& pairs() const { return engine_->pairs(); }
  const Comm& comm() const { return comm_; }
  const io::Job& job() const { return job_; }
  double time() const { return engine_->time(); }
  std::int64_t step_count() const { return engine_->step_count(); }
  std::int64_t rebuilds() const { return engine_->rebuilds(); }
  const Timers& timers() const { return engine_->timers(); }
  void set_strain_reference(const Vec3& L) { progress_.test.reference = L; }
  // Collective: the state at the end of this step, to continue at (phase, phase_step).
  io::CheckpointIO write_checkpoint(const std::string& path, size_t phase, std::int64_t phase_step) {
    return checkpointer_->write(*engine_, path, phase, phase_step);
  }

 private:
  void run_phase(size_t index, std::int64_t first_step);
  void run_minimize(size_t index);  // src/run/minimize_phase.cpp
  bool measure_step(size_t index, double tau, bool row, BoxDriver& driver);
  void replan_from(size_t index);
  std::vector<double> polar_targets(bool has_tau, const BoxDriver& driver, std::int64_t first_step) const;
  void inject_fault();
  AnalysisContext analysis_context() const;
  void start_report() const;
  void progress(size_t phase, std::int64_t k, std::int64_t steps, double tau, bool force);
  void final_report();
  std::string output_dir() const;

  const Comm& comm_;
  io::Job job_;
  RunOptions opt_;
  std::unique_ptr<OutputFolder> folder_;  // (declared before the rest: released last)
  RunProgress progress_;
  Derived derived_;
  ParticleTotals totals_;
  std::vector<PhasePlan> plan_;
  io::CheckpointIO last_read_;
  std::unique_ptr<Engine> engine_;
  std::unique_ptr<Checkpointer> checkpointer_;
  std::unique_ptr<Outputs> outputs_;
  std::vector<MinimizeReport> minimizations_;
  std::string inject_;  // test hook PARDEM_TEST_INJECT, read once per simulation
  double wall_start_ = 0, wall_last_progress_ = 0;
  std::int64_t progress_step_ = 0;
  std::int64_t total_steps_planned_ = 0, steps_at_start_ = 0;
};

}  // namespace pardem
