#pragma once
// A simulation: the state of every rank (particles, box, pair list) and the step loop, driven
// through the phases of a job. Nothing else depends on this module.
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "pardem/analysis/global_quantities.hpp"
#include "pardem/box/box.hpp"
#include "pardem/box/strain_path.hpp"
#include "pardem/core/timer.hpp"
#include "pardem/decomposition/decomposition.hpp"
#include "pardem/forces/forces.hpp"
#include "pardem/halo/halo.hpp"
#include "pardem/io/checkpoint.hpp"
#include "pardem/io/job.hpp"
#include "pardem/io/timeseries.hpp"
#include "pardem/neighbors/pair_list.hpp"
#include "pardem/parallel/comm.hpp"

namespace pardem {

// What the job implies before anything runs: the derived physics and the phases' boxes.
struct PhasePlan {
  io::PhaseSpec spec;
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
  KernelChoice kernel;
};

// The state of one particle, gathered for comparisons between runs (by global id).
struct ParticleState {
  GlobalId id;
  double radius;
  FixedPos pos;
  Vec3 v, w, f, t;
};

struct RunOptions {
  std::string restart;           // a checkpoint to continue (--restart FILE)
  std::string output_dir;        // empty: the job's
  bool write_files = true;       // false: no time series (tests)
  bool quiet = false;            // no progress or start-up report
  bool force_general_kernel = false;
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

  // Lower-level control, used by the phases and by tests.
  void step(const Vec3& next_box, bool record);  // one time step; the box changes affinely
  void evaluate_forces(bool record);             // forces of the current state (springs unchanged)
  GlobalQuantities measure() const;              // from the last recorded evaluation
  PolarDistribution measure_polar() const;
  std::vector<ParticleState> gather_state() const;  // all particles, sorted by id, every rank

  const Box& box() const { return box_; }
  const ParticleStore& store() const { return store_; }
  ParticleStore& store() { return store_; }
  const PairList& pairs() const { return list_; }
  const Comm& comm() const { return comm_; }
  const io::Job& job() const { return job_; }
  double time() const { return time_; }
  std::int64_t step_count() const { return step_; }
  std::int64_t rebuilds() const { return rebuilds_; }
  const Timers& timers() const { return timers_; }
  void set_strain_reference(const Vec3& L) { strain_reference_ = L; }

 private:
  void create_initial_state();
  std::vector<io::ParticleRow> gas_rows(Vec3& L);
  std::vector<io::ParticleRow> file_rows(const std::string& path, Vec3& L);
  std::vector<io::ParticleRow> checkpoint_rows(const std::string& path, bool restart, Vec3& L,
                                               std::vector<HistoryRecord>& records);
  std::vector<HistoryRecord> records_to_owners(const std::vector<HistoryRecord>& records);
  void check_physics();
  void plan_phases();
  void setup_decomposition();
  void rebuild(bool new_keys);
  void forces(bool record, double spring_dt);
  void run_phase(size_t index, std::int64_t first_step);
  void measure_without_advancing();  // records the present contacts; the state is left as it was
  void write_row(size_t phase, double tau, const Vec3& rate, const GlobalQuantities& g);
  void write_polar(size_t phase, double tau, const PolarDistribution& p);
  [[noreturn]] void stop_numerical(bool mine, const std::string& message);
  void inject_fault();
  std::string overrides_text() const;
  std::string inject_;  // test hook PARDEM_TEST_INJECT, read once per simulation
  AnalysisContext analysis_context() const;
  std::vector<io::Column> columns() const;
  void progress(size_t phase, std::int64_t k, std::int64_t steps, double tau, bool force);
  void final_report();
  std::string output_dir() const;
 public:
  // Collective: the state at the end of this step, to continue at (phase, phase_step).
  io::CheckpointIO write_checkpoint(const std::string& path, size_t phase, std::int64_t phase_step);
 private:
  void periodic_checkpoint(size_t phase, std::int64_t phase_step, const char* why);
  void open_time_series();
  void write_snapshot();
  [[noreturn]] void throw_interrupted();
  void write_particles(const std::string& path) const;  // CSV of every particle (rank 0 writes)

  const Comm& comm_;
  io::Job job_;
  RunOptions opt_;
  Derived derived_;
  std::vector<PhasePlan> plan_;
  contact::LawParams law_;
  BackgroundDamping damping_;

  std::int64_t total_particles_ = 0;
  double particle_volume_ = 0.0;  // sum of particle volumes (exact sum: same bits on any rank count)
  // Where the run starts: a checkpoint (restart or branch), and the phase to resume.
  bool from_checkpoint_ = false, resuming_ = false, records_pending_ = false, has_reference_ = false;
  size_t resume_phase_ = 0;
  size_t current_phase_ = 0;                 // where the run is (for an emergency checkpoint)
  std::int64_t current_phase_step_ = 0;
  std::int64_t resume_step_ = 0;
  double checkpoint_dt_ = 0.0;
  Vec3 phase_box_ = Vec3::Ones();  // the box when the current phase began
  std::array<std::uint64_t, 4> rng_state_{};
  io::CheckpointIO last_read_, last_write_;
  bool stop_requested_ = false, wall_checkpoint_due_ = false;
  double wall_last_checkpoint_ = 0.0;
  std::string last_checkpoint_;
  Box box_, box_ref_;
  Vec3 strain_reference_;
  Vec3 strain_rate_ = Vec3::Zero();
  double time_ = 0.0;
  std::int64_t step_ = 0;
  std::int64_t rebuilds_ = 0;
  std::int64_t pairs_evaluated_ = 0, pairs_touching_ = 0;  // summed over force evaluations (this rank)

  std::unique_ptr<Decomposition> dec_;
  std::unique_ptr<Halo> halo_;
  ParticleStore store_;
  PairList list_;
  CellGrid cells_;
  std::vector<HistoryRecord> records_;
  std::vector<ContactSample> samples_;
  bool samples_current_ = false;  // samples_ are of the present state
  ForceReport force_report_;
  bool non_finite_ = false;

  std::unique_ptr<io::TimeSeriesWriter> series_;
  int polar_index_ = 0;
  double last_polar_tau_ = NAN;  // tau of the last polar output (no duplicate at a phase boundary)
  double max_inertial_ = 0.0;
  double snapshot_tau_ = NAN;  // tau of the step being written (NaN outside deform phases)
  Timers timers_;
  double wall_start_ = 0, wall_last_progress_ = 0;
  std::int64_t progress_step_ = 0;
  std::int64_t total_steps_planned_ = 0, steps_done_ = 0, steps_at_start_ = 0;
};

}  // namespace pardem
