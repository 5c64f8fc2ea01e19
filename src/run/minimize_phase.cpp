// A minimize phase: the box scaled affinely to the phase's volume fraction (if given), velocities
// set to zero, then the frictionless elastic energy minimised over the owned particles' positions
// (module minimize) in outer solves, each with ownership frozen; between them the particles
// migrate. It counts as one step (time stands still), writes one time-series row, the history
// minimize-<phase>.csv and the summary minimize-<phase>.json (with solver_view, the TAO solver's
// view minimize-<phase>-solver.txt), and its phase-end checkpoint.
#include <cmath>
#include <cstdio>
#include <memory>

#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/minimize/minimizer.hpp"
#include "pardem/run/engine_objective.hpp"
#include "pardem/run/simulation.hpp"

namespace pardem {

namespace {

// The convergence history, over all outer solves (rank 0 writes it).
struct History {
  struct Row {
    long iteration, evaluations;
    double residual, seconds;
  };
  std::vector<Row> rows;
  long iteration0 = 0, evaluations0 = 0;  // of the outer solves before this one
  double start = 0;
};

void record(void* ctx, long iteration, long evaluations, double residual) {
  auto& h = *static_cast<History*>(ctx);
  h.rows.push_back({h.iteration0 + iteration, h.evaluations0 + evaluations, residual, wall_seconds() - h.start});
}

struct Totals {
  minimize::Result last;
  long iterations = 0, evaluations = 0, solves = 0;
  double seconds = 0, mean_fn = 0;  // <f_n> in force units
};

// `dir`: the output folder, "" when nothing is written.
minimize::Settings settings_of(const io::Job& job, const io::PhaseSpec& ps, double r_mean, const std::string& dir) {
  minimize::Settings s;
  s.solver = minimize::solver_from_name(ps.text("solver"));
  s.force_tolerance = ps.number("force_tolerance");
  s.max_iterations = ps.integer("max_iterations");
  s.energy_floor = ps.number("energy_floor") * job.contact.law.kn * r_mean * r_mean;
  s.petsc_options = ps.text("petsc_options");
  if (ps.flag("solver_view") && !dir.empty()) s.view_file = dir + "/minimize-" + ps.name + "-solver.txt";
  s.where = job.locate("phase." + ps.name);
  return s;
}

// Outer solves until one ends for another reason than a new reference. A failed line search
// (TAO) starts a new solve from where it stopped when that solve made progress.
Totals solve(Engine& engine, const minimize::Settings& base, double margin, History& history) {
  Totals t;
  const double start = wall_seconds();
  EngineObjective objective(engine, margin);
  for (;;) {
    minimize::Settings s = base;
    s.max_iterations = base.max_iterations - t.iterations;
    history.iteration0 = t.iterations;
    history.evaluations0 = t.evaluations;
    t.last = minimize::minimize(engine.comm(), objective, s, record, &history);
    t.iterations += t.last.iterations;
    t.evaluations += t.last.evaluations;
    ++t.solves;
    // (TAO's bncg can report convergence on a gradient that is not the one of its solution: the
    // final evaluation decides, and a new solve continues from there.)
    const bool unconverged =
        t.last.stop == minimize::Stop::Converged && t.last.max_force > 0 && !(t.last.residual() < base.force_tolerance);
    const bool again = t.last.stop == minimize::Stop::NewReference ||
                       ((t.last.stop == minimize::Stop::LineSearchFailed || unconverged) && t.last.iterations > 0);
    if (unconverged && !again) t.last.stop = minimize::Stop::Other;
    if (!again || t.iterations >= base.max_iterations) break;
    engine.migrate();  // (with the grown layer: the next solve is frozen again)
    objective.set_reference();
  }
  t.seconds = wall_seconds() - start;
  t.mean_fn = objective.mean_fn();
  return t;
}

void write_outputs(const std::string& dir, const std::string& phase, const io::PhaseSpec& ps, const Totals& t,
                   const History& h, double volume_fraction) {
  const std::string csv = dir + "/minimize-" + phase + ".csv";
  if (FILE* f = std::fopen(csv.c_str(), "w")) {
    std::fprintf(f, "iteration,evaluations,residual,wall_seconds\n");
    for (const auto& r : h.rows)
      std::fprintf(f, "%ld,%ld,%.17g,%.6f\n", r.iteration, r.evaluations, r.residual, r.seconds);
    std::fclose(f);
  } else {
    throw Error("cannot write " + csv);
  }
  const std::string json = dir + "/minimize-" + phase + ".json";
  FILE* f = std::fopen(json.c_str(), "w");
  if (!f) throw Error("cannot write " + json);
  const minimize::Result& r = t.last;
  std::fprintf(f,
               "{\"phase\": \"%s\", \"solver\": \"%s\", \"force_tolerance\": %.17g, \"stop\": \"%s\", "
               "\"iterations\": %ld, \"evaluations\": %ld, \"solves\": %ld, \"residual\": %.17g, "
               "\"energy\": %.17g, \"mean_fn\": %.17g, \"volume_fraction\": %.17g, \"wall_seconds\": %.6f}\n",
               phase.c_str(), ps.text("solver").c_str(), ps.number("force_tolerance"), minimize::stop_name(r.stop), t.iterations,
               t.evaluations, t.solves, r.residual(), r.energy, t.mean_fn, volume_fraction, t.seconds);
  std::fclose(f);
}

}  // namespace

void Simulation::run_minimize(size_t index) {
  const PhasePlan& p = plan_[index];
  const io::PhaseSpec& ps = p.spec;
  progress_.at.box = engine_->box().lengths();
  progress_.at.phase = index;
  progress_.at.step = 0;
  engine_->set_box(p.box_end);  // affine: the fractional positions stay
  stop_motion(*engine_);
  const double margin = 2.0 * p.migrate_distance;  // (checked against the decomposition at start-up)
  engine_->set_ownership_margin(margin);
  engine_->migrate();
  History history;
  history.start = wall_seconds();
  const Totals t =
      solve(*engine_, settings_of(job_, ps, derived_.r_mean, opt_.write_files ? output_dir() : ""), margin, history);
  engine_->set_ownership_margin(0.0);
  engine_->migrate();
  engine_->evaluate_forces(true);  // the forces that start the next phase, and this row's contacts
  engine_->set_clock(engine_->step_count() + 1, engine_->time());
  ++progress_.steps_done;
  const minimize::Result& r = t.last;
  minimizations_.push_back({ps.name, ps.text("solver"), minimize::stop_name(r.stop), t.iterations, t.evaluations, t.solves,
                            r.residual(), r.energy, t.mean_fn, t.seconds});
  const bool met = r.stop == minimize::Stop::Converged || r.stop == minimize::Stop::Unjammed;
  if (!opt_.quiet)
    log_info(
        format("phase %s: %s %s after %ld iterations, %ld evaluations (%ld solves, %.3f s): "
               "max|F|/<f_n> = %.3g (tolerance %.3g), E_el = %.6g, <f_n> = %.6g%s",
               ps.name.c_str(), ps.text("solver").c_str(), minimize::stop_name(r.stop), t.iterations, t.evaluations, t.solves,
               t.seconds, r.residual(), ps.number("force_tolerance"), r.energy, t.mean_fn, met ? "" : " - NOT converged"));
  {
    ScopedTimer timer(engine_->timers(), Section::Analysis);
    const GlobalQuantities g = measure();
    outputs_->row(*engine_, index, NAN, Vec3::Zero(), progress_.test.reference, g, AxisControl{});
    if (opt_.write_files && comm_.root()) write_outputs(output_dir(), ps.name, ps, t, history, g.volume_fraction);
  }
  engine_->free_tally();
  progress_.at.tau = NAN;  // (no element test continues through a minimisation)
  progress(index, 1, 1, NAN, true);
  outputs_->particles(*engine_, ps.name);
  // Signals were not voted during the solve: vote now.
  const StepVotes mine = checkpointer_->votes();
  checkpointer_->set_votes({comm_.any(mine.stop), false});
  checkpointer_->at_phase_end(*engine_, index);
  if (checkpointer_->stop_requested()) checkpointer_->throw_interrupted(*engine_);
}

}  // namespace pardem
