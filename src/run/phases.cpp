// Running the phases of a job: each phase's box driver moves the box, the Outputs schedule
// decides what is measured and written, the Checkpointer what is saved; relax phases end early
// when their criteria hold.
#include <algorithm>
#include <cmath>

#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/core/memory.hpp"
#include "pardem/run/box_driver.hpp"
#include "pardem/run/phase_kind.hpp"
#include "pardem/run/simulation.hpp"

namespace pardem {

namespace {
// The wall time of each phase, for runs too large to repeat (docs/performance.md, N = 1e7).
void log_phase_done(const std::string& name, std::int64_t steps, double wall_begin) {
  log_info(format("phase %s done: %lld steps in %.1f s wall (its outputs and checkpoint included)", name.c_str(),
                  static_cast<long long>(steps), MPI_Wtime() - wall_begin));
}
}  // namespace

void Simulation::run() {
  outputs_->open(progress_.resume.resuming, engine_->step_count(), derived_.dt, derived_.tc_min, progress_.run_id);
  checkpointer_->install_signals();
  total_steps_planned_ = 0;
  for (size_t k = progress_.resume.phase; k < plan_.size(); ++k) total_steps_planned_ += plan_[k].steps;
  total_steps_planned_ += progress_.steps_done - (progress_.resume.resuming ? progress_.resume.step : 0);
  if (!opt_.quiet) start_report();
  wall_start_ = wall_last_progress_ = wall_seconds();
  checkpointer_->start(engine_->step_count());
  progress_step_ = engine_->step_count();
  steps_at_start_ = progress_.steps_done;
  if (!progress_.resume.resuming) {  // a restart continues a time series that already has this row
    ScopedTimer t(engine_->timers(), Section::Analysis);
    if (progress_.resume.from_checkpoint) engine_->record_without_advancing();
    const GlobalQuantities g = measure();
    outputs_->row(*engine_, 0, NAN, Vec3::Zero(), progress_.test.reference, g, AxisControl{});
  }
  for (size_t k = progress_.resume.phase; k < plan_.size(); ++k)
    run_phase(k, k == progress_.resume.phase ? progress_.resume.step : 0);
  final_report();
}

// The row of an output step; returns true when the driver's stop test says the phase is done.
bool Simulation::measure_step(size_t index, double tau, bool row, BoxDriver& driver) {
  if (!row) return false;
  const GlobalQuantities g = measure();
  outputs_->row(*engine_, index, tau, progress_.at.strain_rate, progress_.test.reference, g, driver.control());
  if (plan_[index].kind->has_tau())
    progress_.test.max_inertial = std::max(progress_.test.max_inertial, g.inertial_number);
  std::string why;
  const bool met = driver.done(g, *engine_, why);
  if (met && !opt_.quiet) log_info(format("phase %s: %s", plan_[index].spec.name.c_str(), why.c_str()));
  return met;
}

// A phase after one whose end box was not known in advance (a stress servo's) is planned again
// from the box it begins at, with every phase after it; the new plan must still fit the
// decomposition (checked as at the start).
void Simulation::replan_from(size_t index) {
  bool unknown = false;
  for (size_t k = 0; k < index; ++k) unknown = unknown || !plan_[k].box_end_known;
  if (!unknown) return;
  RunProgress from = progress_;
  from.resume.phase = index;
  from.resume.resuming = false;
  from.resume.step = 0;
  std::vector<PhasePlan> next = plan_phases(job_, derived_, from, totals_.volume, engine_->box().lengths());
  for (size_t k = index; k < plan_.size(); ++k) plan_[k] = next[k];
  try {
    check_plan_fits(job_, plan_, engine_->box().lengths(), engine_->cutoff(), engine_->decomposition());
  } catch (const Error& e) {
    throw Error(
        format("phase %s begins at box %.5g x %.5g x %.5g (where the stress servo of an earlier phase left "
               "it), too small for this decomposition: %s; continue from the last checkpoint on fewer ranks",
               plan_[index].spec.name.c_str(), engine_->box().length(0), engine_->box().length(1),
               engine_->box().length(2), e.what()));
  }
}

// The requested tau values (output.polar_tau) a phase has still to reach, ascending.
std::vector<double> Simulation::polar_targets(bool has_tau, const BoxDriver& driver, std::int64_t first_step) const {
  std::vector<double> polar;
  if (has_tau)
    for (double tau : job_.output.polar_tau)
      if (tau >= driver.tau(0) && tau <= driver.end_tau() && (first_step == 0 || tau > driver.tau(first_step)))
        polar.push_back(tau);
  std::sort(polar.begin(), polar.end());
  return polar;
}

void Simulation::run_phase(size_t index, std::int64_t first_step) {
  if (first_step == 0) replan_from(index);
  if (plan_[index].kind->minimizes()) return run_minimize(index);
  const PhasePlan& p = plan_[index];
  const io::PhaseSpec& ps = p.spec;
  const PhaseKind& kind = *p.kind;
  if (first_step == 0) progress_.at.box = engine_->box().lengths();
  if (kind.starts_test(ps) && first_step == 0) {  // the element test starts here
    progress_.test.reference = progress_.at.box;
    progress_.test.started = true;
  }
  const DriverStart start{progress_.at.box, progress_.test.reference, derived_.dt, derived_, job_};
  const std::unique_ptr<BoxDriver> driver = kind.driver(p, start);
  if (first_step > 0) {
    driver->restore(progress_.at.driver_state);
    progress_.at.tau = driver->tau(first_step);
  }
  const double wall_begin = MPI_Wtime();
  driver->begin(*engine_);
  checkpointer_->set_driver(driver.get());
  const std::vector<double> polar = polar_targets(kind.has_tau(), *driver, first_step);
  const double tau_begin = driver->tau(0);
  size_t next_polar = 0;
  if (next_polar < polar.size() && polar[next_polar] == tau_begin) {  // the state right now,
    if (progress_.polar.last_tau != tau_begin) {  // unless the previous phase ended there and wrote it
      ScopedTimer t(engine_->timers(), Section::Analysis);
      // (freed after the last output step, or none yet after a restart)
      if (!engine_->tally_current()) engine_->record_without_advancing();
      outputs_->polar(*engine_, index, tau_begin, measure_polar());
    }
    ++next_polar;
  }
  engine_->free_tally();  // (the phase's first measurement is done: not held into the steps)
  bool criteria_met = false;
  std::int64_t k = first_step;
  for (; k < p.steps; ++k) {
    const std::int64_t kk = k + 1;
    const BoxTarget target = driver->at(kk, *engine_);
    progress_.at.strain_rate = target.strain_rate;
    const double tau = target.tau;
    const bool row = outputs_->row_due(ps, kk, p.steps);
    const bool polar_due = next_polar < polar.size() && tau >= polar[next_polar];
    const bool snapshot = outputs_->snapshot_due(kk);
    progress_.at.phase = index;
    progress_.at.step = k;            // (if this step blows up, the emergency checkpoint is of its start)
    engine_->keep_samples(snapshot);  // (a snapshot lists every contact)
    step(target.lengths, row || polar_due || snapshot);
    ++progress_.steps_done;
    progress_.at.tau = tau;
    if (row || polar_due) {
      ScopedTimer timer(engine_->timers(), Section::Analysis);
      criteria_met = measure_step(index, tau, row, *driver);
      for (; next_polar < polar.size() && tau >= polar[next_polar]; ++next_polar)
        outputs_->polar(*engine_, index, polar[next_polar], measure_polar());
    }
    if (snapshot) outputs_->snapshot(*engine_, tau);
    if (row || polar_due || snapshot) memory_mark("output step (contact tally held)");
    // This step's tally is used: freed, it does not add to the peak memory of a checkpoint.
    if (row || polar_due || snapshot) engine_->free_tally();
    progress(index, kk, p.steps, tau, false);
    if (criteria_met) break;
    checkpointer_->after_step(*engine_, index, kk, p.steps);
    if (checkpointer_->stop_requested() && kk < p.steps) break;
  }
  const bool finished = criteria_met || k >= p.steps;
  if (const std::string note = driver->unfinished(); !criteria_met && finished && !note.empty() && !opt_.quiet)
    log_info(format("phase %s: %s", ps.name.c_str(), note.c_str()));
  progress_.at.strain_rate = Vec3::Zero();
  if (!finished) checkpointer_->throw_interrupted(*engine_);  // a signal arrived: the checkpoint is written
  driver->end(*engine_);
  checkpointer_->set_driver(nullptr);
  progress_.at.tau = driver->end_tau();
  // Steps a relax phase did not need no longer count towards the ETA.
  total_steps_planned_ -= p.steps - std::min<std::int64_t>(k + 1, p.steps);
  progress(index, std::min<std::int64_t>(k + 1, p.steps), p.steps, NAN, true);
  outputs_->particles(*engine_, ps.name);
  checkpointer_->at_phase_end(*engine_, index);
  if (!opt_.quiet) log_phase_done(ps.name, std::min<std::int64_t>(k + 1, p.steps) - first_step, wall_begin);
  if (checkpointer_->stop_requested()) checkpointer_->throw_interrupted(*engine_);
}

}  // namespace pardem
