// Running the phases of a job: each phase's box driver moves the box, the Outputs schedule
// decides what is measured and written, the Checkpointer what is saved; relax phases end early
// when their criteria hold.
#include <algorithm>
#include <cmath>

#include "pardem/core/log.hpp"
#include "pardem/run/box_driver.hpp"
#include "pardem/run/simulation.hpp"

namespace pardem {

void Simulation::run() {
  outputs_->open(progress_.resuming, engine_->step_count(), derived_.dt, derived_.tc_min);
  checkpointer_->install_signals();
  total_steps_planned_ = 0;
  for (size_t k = progress_.resume_phase; k < plan_.size(); ++k) total_steps_planned_ += plan_[k].steps;
  total_steps_planned_ += progress_.steps_done - (progress_.resuming ? progress_.resume_step : 0);
  if (!opt_.quiet) start_report();
  wall_start_ = wall_last_progress_ = wall_seconds();
  checkpointer_->start(engine_->step_count());
  progress_step_ = engine_->step_count();
  steps_at_start_ = progress_.steps_done;
  if (!progress_.resuming) {  // a restart continues a time series that already has this row
    ScopedTimer t(engine_->timers(), Section::Analysis);
    if (progress_.from_checkpoint) engine_->record_without_advancing();
    const GlobalQuantities g = measure();
    outputs_->row(*engine_, 0, NAN, Vec3::Zero(), progress_.strain_reference, g);
  }
  for (size_t k = progress_.resume_phase; k < plan_.size(); ++k)
    run_phase(k, k == progress_.resume_phase ? progress_.resume_step : 0);
  final_report();
}

// The row of an output step; returns true when a relax phase's criteria hold.
bool Simulation::measure_step(size_t index, double tau, bool row, bool deform) {
  if (!row) return false;
  const io::PhaseSpec& ps = plan_[index].spec;
  const GlobalQuantities g = measure();
  outputs_->row(*engine_, index, tau, progress_.strain_rate, progress_.strain_reference, g);
  if (deform) progress_.max_inertial = std::max(progress_.max_inertial, g.inertial_number);
  if (ps.kind != io::PhaseKind::Relax || !(ps.kinetic_ratio > 0 || ps.unbalanced_force > 0)) return false;
  const double ratio = (g.e_kin + g.e_kin_rot) / g.e_el_normal;
  const bool met = (ps.kinetic_ratio == 0 || ratio < ps.kinetic_ratio) &&
                   (ps.unbalanced_force == 0 || g.mean_unbalanced < ps.unbalanced_force);
  if (met && !opt_.quiet)
    log_info(format("phase %s: relaxed at t = %.6g: E_kin/E_el = %.3g, unbalanced force %.3g", ps.name.c_str(),
                    engine_->time(), ratio, g.mean_unbalanced));
  return met;
}

void Simulation::run_phase(size_t index, std::int64_t first_step) {
  if (plan_[index].spec.kind == io::PhaseKind::Minimize) return run_minimize(index);
  const PhasePlan& p = plan_[index];
  const io::PhaseSpec& ps = p.spec;
  const bool deform = ps.kind == io::PhaseKind::Deform;
  if (first_step == 0) progress_.phase_box = engine_->box().lengths();
  if (deform && ps.tau_begin == 0.0 && first_step == 0) {  // the element test starts here
    progress_.strain_reference = progress_.phase_box;
    progress_.has_reference = true;
  }
  const auto driver = make_box_driver(p, progress_.phase_box, progress_.strain_reference, derived_.dt);
  std::vector<double> polar;  // requested tau values this phase has still to reach, ascending
  if (deform)
    for (double tau : job_.output.polar_tau)
      if (tau >= ps.tau_begin && tau <= ps.tau_end && (first_step == 0 || tau > driver->tau(first_step)))
        polar.push_back(tau);
  std::sort(polar.begin(), polar.end());
  size_t next_polar = 0;
  if (next_polar < polar.size() && polar[next_polar] == ps.tau_begin) {  // the state right now,
    if (progress_.last_polar_tau != ps.tau_begin) {  // unless the previous phase ended there and wrote it
      ScopedTimer t(engine_->timers(), Section::Analysis);
      // (freed after the last output step, or none yet after a restart)
      if (!engine_->samples_current()) engine_->record_without_advancing();
      outputs_->polar(*engine_, index, ps.tau_begin, measure_polar());
    }
    ++next_polar;
  }
  bool criteria_met = false;
  std::int64_t k = first_step;
  for (; k < p.steps; ++k) {
    const std::int64_t kk = k + 1;
    const BoxTarget target = driver->at(kk, *engine_);
    progress_.strain_rate = target.strain_rate;
    const double tau = target.tau;
    const bool row = outputs_->row_due(ps, kk, p.steps);
    const bool polar_due = next_polar < polar.size() && tau >= polar[next_polar];
    const bool snapshot = outputs_->snapshot_due(kk);
    progress_.phase = index;
    progress_.phase_step = k;  // (if this step blows up, the emergency checkpoint is of its start)
    step(target.lengths, row || polar_due || snapshot);
    ++progress_.steps_done;
    if (row || polar_due) {
      ScopedTimer timer(engine_->timers(), Section::Analysis);
      criteria_met = measure_step(index, tau, row, deform);
      for (; next_polar < polar.size() && tau >= polar[next_polar]; ++next_polar)
        outputs_->polar(*engine_, index, polar[next_polar], measure_polar());
    }
    if (snapshot) outputs_->snapshot(*engine_, tau);
    // This step's contact samples have been used: freed, they do not add to the peak memory of
    // a checkpoint that follows (~450 bytes per particle).
    if (row || polar_due || snapshot) engine_->free_samples();
    progress(index, kk, p.steps, tau, false);
    if (criteria_met) break;
    checkpointer_->after_step(*engine_, index, kk, p.steps);
    if (checkpointer_->stop_requested() && kk < p.steps) break;
  }
  const bool finished = criteria_met || k >= p.steps;
  if (ps.kind == io::PhaseKind::Relax && (ps.kinetic_ratio > 0 || ps.unbalanced_force > 0) && !criteria_met &&
      finished && !opt_.quiet)
    log_info(format("phase %s: reached its duration before the relaxation criteria", ps.name.c_str()));
  progress_.strain_rate = Vec3::Zero();
  if (!finished) checkpointer_->throw_interrupted(*engine_);  // a signal arrived: the checkpoint is written
  // Steps a relax phase did not need no longer count towards the ETA.
  total_steps_planned_ -= p.steps - std::min<std::int64_t>(k + 1, p.steps);
  progress(index, std::min<std::int64_t>(k + 1, p.steps), p.steps, NAN, true);
  outputs_->particles(*engine_, ps.name);
  checkpointer_->at_phase_end(*engine_, index);
  if (checkpointer_->stop_requested()) checkpointer_->throw_interrupted(*engine_);
}

}  // namespace pardem
