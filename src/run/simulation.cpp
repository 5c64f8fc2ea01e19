// A job run as a composition: the initial state, the derived physics and the plan make an
// Engine; the phases drive it (src/run/phases.cpp) with the Outputs and the Checkpointer.
#include "pardem/run/simulation.hpp"

#include <cstdlib>

#include "pardem/core/log.hpp"
#include "pardem/core/memory.hpp"
#include "pardem/run/initial_state.hpp"

namespace pardem {

Simulation::Simulation(const Comm& comm, io::Job job, RunOptions options)
    : comm_(comm), job_(std::move(job)), opt_(std::move(options)) {
  log_set_rank(comm_.rank());
  if (const char* spec = std::getenv("PARDEM_TEST_INJECT")) inject_ = spec;
  wall_start_ = wall_last_progress_ = wall_seconds();
  std::int64_t step = 0;
  double time = 0.0;
  if (opt_.restart == "latest")
    opt_.restart = latest_checkpoint(comm_, output_dir(), recorded_run_id(comm_, output_dir()));
  if (opt_.restart.empty() && !job_.particles.start_from.empty())
    refuse_input_among_outputs(comm_, output_dir(), job_.particles.start_from, job_.locate("particles.start_from"));
  InitialState init = initial_state(comm_, job_, opt_.restart, progress_, step, time);
  memory_mark("initial state");
  last_read_ = init.read;
  totals_ = particle_totals(comm_, init.rows);
  derived_ = derive_physics(job_, totals_, opt_.force_general_kernel);
  if (progress_.resume.resuming && progress_.resume.dt != derived_.dt)
    log_warn(
        format("restart with dt = %.17g, the checkpoint was written with dt = %.17g: the run "
               "continues, but not exactly as it would have",
               derived_.dt, progress_.resume.dt));
  plan_ = plan_phases(job_, derived_, progress_, totals_.volume, init.box);
  const EngineConfig config = engine_config(job_, derived_);
  // (its checks against the rank count are job errors too)
  auto decomposition = job_decomposition(job_, plan_, init.box, 2.0 * config.r_max + config.skin, comm_);
  // The job is valid: the folder is created, locked and claimed only now (a bad job writes nothing).
  if (opt_.claim_folder) {
    folder_ = std::make_unique<OutputFolder>(comm_, output_dir());
    progress_.run_id = folder_->claim(opt_.restart, progress_.run_id, opt_.overwrite);
  }
  engine_ = std::make_unique<Engine>(comm_, config, std::move(decomposition), Box(init.box), Box(init.box_ref),
                                     std::move(init.rows), std::move(init.records),
                                     progress_.resume.from_checkpoint ? EngineStart::Resume : EngineStart::Fresh);
  engine_->set_clock(step, time);
  memory_mark("engine built (rows moved in, first rebuild)");
  engine_->timers().add(Section::IO, last_read_.seconds);
  checkpointer_ = std::make_unique<Checkpointer>(comm_, job_, output_dir(), opt_.write_files, opt_.quiet, progress_,
                                                 engine_->timers());
  outputs_ = std::make_unique<Outputs>(comm_, job_, output_dir(), opt_.write_files, progress_.polar, engine_->timers());
  // The state as it is, for a post-mortem (every rank is there: the decision was collective).
  engine_->set_blowup_handler([this] { return checkpointer_->emergency(*engine_); });
}

Simulation::~Simulation() = default;

std::string Simulation::output_dir() const { return opt_.output_dir.empty() ? job_.output_dir : opt_.output_dir; }

void Simulation::step(const Vec3& next_box, bool record) {
  checkpointer_->set_votes(engine_->step(next_box, record, checkpointer_->votes()));
  inject_fault();
}

// Test hook PARDEM_TEST_INJECT=STEP:velocity|force: after step STEP, the owner of particle 0 gets
// a NaN velocity or an infinite force, so tests can check that the run stops within one step.
void Simulation::inject_fault() {
  if (inject_.empty()) return;
  const long at = std::atol(inject_.c_str());
  if (engine_->step_count() != at) return;
  const bool force = inject_.find("force") != std::string::npos;
  ParticleStore& s = engine_->store();
  for (Index i = 0; i < s.n_owned; ++i) {
    if (s.gid[i] != 0) continue;
    if (force)
      s.force(i)[1] = INFINITY;
    else
      s.v[i][0] = NAN;
    engine_->mark_non_finite();
  }
}

AnalysisContext Simulation::analysis_context() const {
  AnalysisContext c;
  c.box = &engine_->box();
  c.strain_reference = progress_.test.reference;
  c.strain_rate = progress_.at.strain_rate;
  c.law = engine_->config().law;
  c.damping = engine_->config().damping;
  c.friction = c.law.mu > 0.0;
  return c;
}

GlobalQuantities Simulation::measure() const {
  GlobalQuantities g = compute_global(comm_, engine_->store(), engine_->tally(), analysis_context());
  g.max_overlap_ratio = comm_.max(engine_->force_report().max_overlap_ratio);
  return g;
}

PolarDistribution Simulation::measure_polar() const { return compute_polar(comm_, engine_->tally()); }

}  // namespace pardem
