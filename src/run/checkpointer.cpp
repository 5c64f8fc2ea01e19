// Checkpoints of a running job (written at phase ends, periodically, on a signal, at a blow-up)
// and the RunState they carry.
#include "pardem/run/checkpointer.hpp"

#include <dirent.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <utility>

#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/core/memory.hpp"
#include "signals.hpp"

namespace pardem {

namespace {
constexpr const char* kPeriodicPrefix = "checkpoint-step";
}

const char* Checkpointer::stop_reason() const {
  return stop_step_ >= 0 && !signal_pending() ? "stop step" : (votes_.stop ? "signal" : "periodic");
}

std::string checkpoint_path(const std::string& dir, CheckpointKind kind, const std::string& phase, std::int64_t step) {
  switch (kind) {
    case CheckpointKind::PhaseEnd:
      return dir + "/checkpoint-" + phase + ".h5";
    case CheckpointKind::Periodic:
      return dir + "/" + kPeriodicPrefix + format("%012lld.h5", static_cast<long long>(step));
    case CheckpointKind::Emergency:
      return dir + "/checkpoint-emergency.h5";
  }
  return dir + "/checkpoint.h5";
}

std::string overrides_text(const io::Job& job) {
  std::string s;
  for (const auto& o : job.overrides) s += o + "\n";
  return s;
}

void restore_progress(const io::Job& job, const std::string& path, const io::RunState& st, bool restart,
                      RunProgress& progress, std::int64_t& step, double& time) {
  progress.test.reference = st.strain_reference;
  progress.test.started = st.has_strain_reference;
  progress.rng = st.rng;
  progress.resume.from_checkpoint = true;
  if (!restart) return;
  progress.run_id = st.run_id;
  if (st.phase < static_cast<std::int64_t>(job.phases.size()) &&
      job.phases[static_cast<size_t>(st.phase)].name != st.phase_name) {
    throw JobError(
        format("%s: the checkpoint continues phase %lld '%s', but phase %lld of %s is '%s': "
               "restart with the job that wrote it (or start a new job from it with "
               "particles.start_from)",
               path.c_str(), static_cast<long long>(st.phase), st.phase_name.c_str(), static_cast<long long>(st.phase),
               job.file.c_str(), job.phases[static_cast<size_t>(st.phase)].name.c_str()));
  }
  progress.resume.resuming = true;
  step = st.step;
  time = st.time;
  progress.resume.phase = static_cast<size_t>(st.phase);
  progress.resume.step = st.phase_step;
  progress.at.box = st.phase_box;
  progress.steps_done = st.steps_done;
  progress.polar.index = static_cast<int>(st.polar_index);
  progress.polar.last_tau = st.last_polar_tau;
  progress.test.max_inertial = st.max_inertial;
  progress.resume.dt = st.dt;
  progress.at.tau = st.tau;
  progress.at.driver_state = st.driver_state;
}

Checkpointer::Checkpointer(const Comm& comm, const io::Job& job, std::string dir, bool enabled, bool quiet,
                           RunProgress& progress, Timers& timers)
    : comm_(comm),
      job_(job),
      dir_(std::move(dir)),
      enabled_(enabled),
      quiet_(quiet),
      progress_(progress),
      timers_(timers) {}

io::CheckpointIO Checkpointer::write(const Engine& engine, const std::string& path, size_t phase,
                                     std::int64_t phase_step) {
  ScopedTimer timer(timers_, Section::IO);
  io::RunState st;
  st.step = engine.step_count();
  st.time = engine.time();
  st.phase = static_cast<std::int64_t>(phase);
  st.phase_step = phase_step;
  st.phase_name = phase < job_.phases.size() ? job_.phases[phase].name : "";
  st.tau = progress_.at.tau;  // after this step, or at the end of the phase that just ended
  if (driver_ && phase_step > 0) st.driver_state = driver_->state(engine);
  st.box = engine.box().lengths();
  st.box_ref = engine.box_ref().lengths();
  st.phase_box = phase_step > 0 ? progress_.at.box : engine.box().lengths();  // a new phase would begin here
  st.strain_reference = progress_.test.reference;
  st.has_strain_reference = progress_.test.started;
  st.rng = progress_.rng;
  st.steps_done = progress_.steps_done;
  st.polar_index = progress_.polar.index;
  st.last_polar_tau = progress_.polar.last_tau;
  st.max_inertial = progress_.test.max_inertial;
  st.dt = engine.config().dt;
  st.job_text = job_.text;
  st.job_overrides = overrides_text(job_);
  st.job_file = job_.file;
  st.run_id = progress_.run_id;
  memory_mark("before a checkpoint");
  const std::unique_ptr<RowSource> source = engine.row_source();
  last_write_ = io::write_checkpoint(comm_, path, st, *source);
  memory_mark("after the checkpoint");
  last_checkpoint_ = path;
  wall_last_checkpoint_ = wall_seconds();
  return last_write_;
}

void Checkpointer::install_signals() {
  if (job_.checkpoint.on_signal) install_stop_signals();
}

void Checkpointer::start(std::int64_t step) {
  wall_last_checkpoint_ = wall_seconds();
  start_step_ = step;
}

void Checkpointer::note_stop_step(const Engine& engine) {
  const std::int64_t s = engine.step_count();
  const auto& stops = job_.checkpoint.stop_at_steps;
  if (s > start_step_ && std::binary_search(stops.begin(), stops.end(), s)) {
    votes_.stop = true;
    stop_step_ = s;
  }
}

StepVotes Checkpointer::votes() const {
  StepVotes v;
  v.stop = signal_pending();
  v.checkpoint = comm_.root() && job_.checkpoint.every_minutes > 0 &&
                 wall_seconds() - wall_last_checkpoint_ >= 60.0 * job_.checkpoint.every_minutes;
  return v;
}

void Checkpointer::after_step(const Engine& engine, size_t phase, std::int64_t kk, std::int64_t steps) {
  note_stop_step(engine);
  const bool periodic_due =
      (job_.checkpoint.every_steps > 0 && engine.step_count() % job_.checkpoint.every_steps == 0) || votes_.checkpoint;
  if (kk < steps && (periodic_due || votes_.stop)) periodic(engine, phase, kk, stop_reason());
  hold_for_test(engine.step_count(), comm_.root());  // (after this step's checkpoint)
}

void Checkpointer::at_phase_end(const Engine& engine, size_t phase) {
  note_stop_step(engine);  // (a relax phase that ends early skips after_step)
  if (enabled_ && job_.checkpoint.at_phase_end) {
    const std::string path = checkpoint_path(dir_, CheckpointKind::PhaseEnd, job_.phases[phase].name);
    write(engine, path, phase + 1, 0);
    if (!quiet_)
      log_info(format("checkpoint %s (%.1f MB, %.3f s)", path.c_str(), last_write_.bytes / 1e6, last_write_.seconds));
  } else if (job_.checkpoint.every_steps > 0 && engine.step_count() % job_.checkpoint.every_steps == 0) {
    periodic(engine, phase + 1, 0, "periodic");
  } else if (votes_.stop || votes_.checkpoint) {
    periodic(engine, phase + 1, 0, votes_.stop ? stop_reason() : "periodic");
  }
}

void Checkpointer::periodic(const Engine& engine, size_t phase, std::int64_t phase_step, const char* why) {
  if (!enabled_) return;
  const std::string path = checkpoint_path(dir_, CheckpointKind::Periodic, "", engine.step_count());
  write(engine, path, phase, phase_step);
  if (!quiet_)
    log_info(
        format("checkpoint %s (%s, %.1f MB, %.3f s)", path.c_str(), why, last_write_.bytes / 1e6, last_write_.seconds));
  if (!comm_.root()) return;
  // Keep the newest `keep` periodic checkpoints (names sort by step).
  std::vector<std::string> names;
  if (DIR* d = opendir(dir_.c_str())) {
    while (dirent* e = readdir(d)) {
      const std::string n = e->d_name;
      if (n.rfind(kPeriodicPrefix, 0) == 0 && n.size() > 3 && n.substr(n.size() - 3) == ".h5") names.push_back(n);
    }
    closedir(d);
  }
  std::sort(names.begin(), names.end());
  for (size_t k = 0; k + static_cast<size_t>(job_.checkpoint.keep) < names.size(); ++k)
    std::remove((dir_ + "/" + names[k]).c_str());
}

std::string Checkpointer::emergency(const Engine& engine) {
  if (!enabled_) return "";
  const std::string path = checkpoint_path(dir_, CheckpointKind::Emergency);
  try {
    write(engine, path, progress_.at.phase, progress_.at.step);
    return "; the state is in " + path;
  } catch (const std::exception& e) {
    return std::string("; no emergency checkpoint: ") + e.what();
  }
}

void Checkpointer::throw_interrupted(const Engine& engine) const {
  const std::string how =
      format("mpirun -np %d pardem-mpi %s --restart %s", comm_.size(), job_.file.c_str(), last_checkpoint_.c_str());
  if (stop_step_ >= 0 && !signal_pending())
    throw Error(format("stopped at step %lld (checkpoint.stop_at_steps) after writing %s; continue with: %s",
                       static_cast<long long>(stop_step_), last_checkpoint_.c_str(), how.c_str()),
                kExitInterrupted);
  const int sig = pending_signal_number();
  throw Error(format("stopped by signal %d (%s) at step %lld after writing %s; continue with: %s", sig,
                     sig == 15 ? "SIGTERM" : (sig == 10 ? "SIGUSR1" : "signal"),
                     static_cast<long long>(engine.step_count()), last_checkpoint_.c_str(), how.c_str()),
              kExitInterrupted);
}

}  // namespace pardem
