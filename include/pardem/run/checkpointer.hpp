#pragma once
// Checkpoints of a running job: the RunState of a checkpoint (built from the engine and the
// run's progress, and read back into them), the file names (checkpoint_path, the only place),
// the schedule (phase ends, every N steps, every M minutes of wall time, on a signal), the stop
// signals, and the emergency checkpoint of a blow-up.
#include <cstdint>
#include <string>

#include "pardem/engine/engine.hpp"
#include "pardem/io/checkpoint.hpp"
#include "pardem/io/job.hpp"
#include "pardem/run/box_driver.hpp"
#include "pardem/run/plan.hpp"

namespace pardem {

enum class CheckpointKind {
  PhaseEnd,  // checkpoint-<phase>.h5
  Periodic,  // checkpoint-step<012 digits>.h5 (the newest `keep` are kept)
  Emergency  // checkpoint-emergency.h5 (the state when a blow-up was found)
};

// The file name of a checkpoint in `dir`: `phase` names a phase-end checkpoint, `step` a
// periodic one.
std::string checkpoint_path(const std::string& dir, CheckpointKind kind, const std::string& phase = "",
                            std::int64_t step = 0);

// Sets the run's progress, step and time from a checkpoint's state: a restart (`restart`)
// continues its phase; otherwise the job's first phase starts from it. Throws JobError if a
// restart's job does not have the checkpoint's phase.
void restore_progress(const io::Job& job, const std::string& path, const io::RunState& st, bool restart,
                      RunProgress& progress, std::int64_t& step, double& time);

class Checkpointer {
 public:
  // `dir`: the output directory; `enabled` false (tests): no file is ever written.
  Checkpointer(const Comm& comm, const io::Job& job, std::string dir, bool enabled, bool quiet, RunProgress& progress,
               Timers& timers);

  // Collective: the state at the end of this step, to continue at (phase, phase_step).
  io::CheckpointIO write(const Engine& engine, const std::string& path, size_t phase, std::int64_t phase_step);
  // SIGTERM / SIGUSR1 set a flag (job key checkpoint.on_signal), voted in the next step.
  void install_signals();
  // This rank's votes for the step's reduction: a signal arrived; a wall-time checkpoint is due
  // (rank 0's clock decides).
  StepVotes votes() const;
  void set_votes(const StepVotes& all) { votes_ = all; }
  bool stop_requested() const { return votes_.stop; }
  // After step kk of `steps` of phase `phase`: a periodic or signal checkpoint if one is due.
  void after_step(const Engine& engine, size_t phase, std::int64_t kk, std::int64_t steps);
  // At the end of phase `phase` (the next one starts at its step 0).
  void at_phase_end(const Engine& engine, size_t phase);
  // Writes the emergency checkpoint (collective); returns the text for the diagnosis.
  std::string emergency(const Engine& engine);
  [[noreturn]] void throw_interrupted(const Engine& engine) const;
  // The run (or its continuation) starts at step `step`: the wall clock of every_minutes starts
  // now, and only stop steps after `step` count.
  void start(std::int64_t step);
  const io::CheckpointIO& last_write() const { return last_write_; }
  // The box driver of the phase being run (its state goes into checkpoints in the middle of the
  // phase), or null between phases.
  void set_driver(const BoxDriver* driver) { driver_ = driver; }

 private:
  void periodic(const Engine& engine, size_t phase, std::int64_t phase_step, const char* why);
  const char* stop_reason() const;  // for the log line of a checkpoint
  // A step of checkpoint.stop_at_steps reached: every rank knows it without a vote.
  void note_stop_step(const Engine& engine);

  const Comm& comm_;
  const io::Job& job_;
  std::string dir_;
  bool enabled_, quiet_;
  RunProgress& progress_;
  Timers& timers_;
  StepVotes votes_;
  double wall_last_checkpoint_ = 0.0;
  io::CheckpointIO last_write_;
  std::string last_checkpoint_;
  std::int64_t start_step_ = 0;
  std::int64_t stop_step_ = -1;  // the stop step that ended the run (-1: none, or a signal)
  const BoxDriver* driver_ = nullptr;
};

// The --set overrides of a run, one per line: with the job text they say what was really run.
std::string overrides_text(const io::Job& job);

}  // namespace pardem
