// The step loop: kick-drift, affine box change, one global decision (rebuild? blow-up?), halo,
// forces, kick. The only per-step collective is one max-reduction of four numbers.
#include "pardem/run/simulation.hpp"

#include <algorithm>
#include <array>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <cmath>
#include <numeric>

#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/integrate/verlet.hpp"
#include "signals.hpp"

namespace pardem {

Simulation::Simulation(const Comm& comm, io::Job job, RunOptions options)
    : comm_(comm), job_(std::move(job)), opt_(std::move(options)) {
  log_set_rank(comm_.rank());
  if (const char* spec = std::getenv("PARDEM_TEST_INJECT")) inject_ = spec;
  wall_start_ = wall_last_progress_ = wall_seconds();
  create_initial_state();
  // A checkpoint brings the keys, reference positions and forces of its step: reusing them (not
  // recomputing) is what makes a restart continue bit for bit.
  rebuild(!from_checkpoint_);
  if (!from_checkpoint_) evaluate_forces(true);  // forces at t = 0 start the integrator
}

Simulation::~Simulation() = default;

void Simulation::rebuild(bool new_keys) {
  if (!records_pending_) {  // (after a checkpoint was read, records_ already holds its contacts)
    records_.clear();
    extract_history(list_, store_, records_);
  }
  records_pending_ = false;
  store_.drop_ghosts();
  {
    ScopedTimer t(timers_, Section::Halo);
    halo_->migrate(store_, records_);
  }
  ScopedTimer t(timers_, Section::Neighbors);
  if (new_keys) {
    for (Index i = 0; i < store_.n_owned; ++i) {
      store_.key[i] = spatial_key(store_.pos[i], store_.gid[i]);
      store_.pos_ref[i] = store_.pos[i];
    }
    box_ref_ = box_;
  }
  // Owned particles in key order: the force loop then walks memory in space order.
  std::vector<Index> order(static_cast<size_t>(store_.n_owned));
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](Index a, Index b) { return store_.key[a] < store_.key[b]; });
  store_.permute_owned(order);
  sort_unique(records_);

  const double rc = 2.0 * derived_.r_max + job_.neighbors.skin;
  std::array<double, 3> halo, begin, width;
  for (int a = 0; a < 3; ++a) {
    halo[a] = rc / box_.length(a);
    dec_->extent(a, begin[a], width[a]);
  }
  {
    ScopedTimer h(timers_, Section::Halo);
    halo_->build_ghosts(store_, halo);
  }
  build_cells(store_, box_, rc, begin, width, halo, cells_);
  NeighborStats stats;
  build_pair_list(store_, box_, cells_, job_.neighbors.skin, records_, list_, stats);
  ++rebuilds_;
}

void Simulation::evaluate_forces(bool record) { forces(record, 0.0); }

// spring_dt: the time over which the tangential springs grow (dt in a step, 0 when the forces of
// the present state are evaluated without advancing it, e.g. at t = 0).
void Simulation::forces(bool record, double spring_dt) {
  {
    ScopedTimer t(timers_, Section::Halo);
    halo_->forward(store_, derived_.kernel.friction);
  }
  ScopedTimer t(timers_, Section::Pair);
  compute_forces(store_, list_, box_, law_, damping_, spring_dt, derived_.kernel,
                 record ? &samples_ : nullptr, force_report_);
  samples_current_ = record;
  pairs_evaluated_ += static_cast<std::int64_t>(list_.size());
  pairs_touching_ += force_report_.touching;
}

void Simulation::step(const Vec3& next_box, bool record) {
  const double dt = derived_.dt;
  const bool rotation = derived_.kernel.friction;
  MotionReport motion;
  {
    ScopedTimer t(timers_, Section::Integrate);
    const Box next(next_box);
    kick_drift(store_, box_, next, dt, rotation, motion, job_.time.integrator != "half-step");
    box_ = next;  // affine: the fractional positions follow the box
  }
  // One reduction decides everything global: rebuild, blow-up, signal (any rank), and a wall-time
  // checkpoint (rank 0's clock).
  const bool wall_due = comm_.root() && job_.checkpoint.every_minutes > 0 &&
                        wall_seconds() - wall_last_checkpoint_ >= 60.0 * job_.checkpoint.every_minutes;
  std::array<double, 6> red{motion.max_displacement, motion.max_step,
                             force_report_.max_overlap_ratio, non_finite_ ? 1.0 : 0.0,
                             signal_pending() ? 1.0 : 0.0, wall_due ? 1.0 : 0.0};
  const std::array<double, 6> mine = red;  // (no allocation in the step loop)
  MPI_Allreduce(MPI_IN_PLACE, red.data(), static_cast<int>(red.size()), MPI_DOUBLE, MPI_MAX, comm_.raw());

  stop_requested_ = red[4] > 0;
  wall_checkpoint_due_ = red[5] > 0;
  const double skin = job_.neighbors.skin;
  if (red[3] > 0) {
    std::string msg;
    if (non_finite_) {
      const Index i = first_non_finite(store_);
      const Vec3 x = box_.position(store_.pos[i]);
      msg = format("non-finite state after step %lld (t = %.6g): particle %u at (%.6g, %.6g, %.6g) has "
                   "v = (%.4g, %.4g, %.4g), f = (%.4g, %.4g, %.4g); dt = %.4g = tc_min / %.4g",
                   static_cast<long long>(step_), time_, store_.gid[i], x[0], x[1], x[2],
                   store_.v[i][0], store_.v[i][1], store_.v[i][2], store_.f[i][0], store_.f[i][1],
                   store_.f[i][2], dt, derived_.tc_min / dt);
    }
    stop_numerical(non_finite_, msg);
  }
  if (red[2] > job_.safety.max_overlap) {
    const auto& r = force_report_;
    stop_numerical(mine[2] == red[2],
                   format("overlap too large at step %lld (t = %.6g): particles %u and %u overlap by "
                          "%.4g = %.4g of the smaller radius (limit safety.max_overlap = %.4g); "
                          "dt = %.4g = tc_min / %.4g. Causes: a time step too large for the "
                          "velocities, compression too fast or too far for kn, or a bad insertion",
                          static_cast<long long>(step_), time_, r.worst_a, r.worst_b, r.worst_delta,
                          r.max_overlap_ratio, job_.safety.max_overlap, dt, derived_.tc_min / dt));
  }
  if (red[1] > skin) {
    stop_numerical(mine[1] == red[1],
                   format("particle %u moved %.4g in one step at step %lld (t = %.6g), more than the "
                          "neighbor skin %.4g (speed %.4g > skin/dt = %.4g): contacts would be "
                          "missed or tunnelled through. dt = %.4g = tc_min / %.4g",
                          fastest_particle(store_, dt), motion.max_step, static_cast<long long>(step_), time_,
                          skin, motion.max_step / dt, skin / dt, dt, derived_.tc_min / dt));
  }
  // Rebuild when a pair that was beyond a_i + a_j + skin at the last rebuild could now touch:
  // two displacements plus the affine shrinkage of the gap (lambda = smallest length ratio).
  double lambda = 1.0;
  for (int a = 0; a < 3; ++a) lambda = std::min(lambda, box_.length(a) / box_ref_.length(a));
  const double allowance = lambda * skin - (1.0 - lambda) * 2.0 * derived_.r_max;
  if (2.0 * red[0] >= allowance) rebuild(true);
  forces(record, dt);
  {
    ScopedTimer t(timers_, Section::Integrate);
    non_finite_ = kick(store_, dt, rotation) >= 0;
  }
  ++step_;
  time_ += dt;
  inject_fault();
}

void Simulation::stop_numerical(bool mine, const std::string& message) {
  int who = mine ? comm_.rank() : INT_MAX;
  MPI_Allreduce(MPI_IN_PLACE, &who, 1, MPI_INT, MPI_MIN, comm_.raw());
  int n = comm_.rank() == who ? static_cast<int>(message.size()) : 0;
  MPI_Bcast(&n, 1, MPI_INT, who, comm_.raw());
  std::string text = comm_.rank() == who ? message : std::string(static_cast<size_t>(n), ' ');
  MPI_Bcast(text.data(), n, MPI_CHAR, who, comm_.raw());
  // The state as it is, for a post-mortem (every rank is here: the decision was collective).
  if (opt_.write_files) {
    const std::string path = output_dir() + "/checkpoint-emergency.h5";
    try {
      write_checkpoint(path, current_phase_, current_phase_step_);
      text += "; the state is in " + path;
    } catch (const std::exception& e) {
      text += std::string("; no emergency checkpoint: ") + e.what();
    }
  }
  throw NumericalError("numerical blow-up: " + text);
}

// Test hook PARDEM_TEST_INJECT=STEP:velocity|force: after step STEP, the owner of particle 0 gets
// a NaN velocity or an infinite force, so tests can check that the run stops within one step.
void Simulation::inject_fault() {
  if (inject_.empty()) return;
  const long at = std::atol(inject_.c_str());
  if (step_ != at) return;
  const bool force = inject_.find("force") != std::string::npos;
  for (Index i = 0; i < store_.n_owned; ++i) {
    if (store_.gid[i] != 0) continue;
    if (force) store_.f[i][1] = INFINITY;
    else store_.v[i][0] = NAN;
    non_finite_ = true;
  }
}

AnalysisContext Simulation::analysis_context() const {
  AnalysisContext c;
  c.box = &box_;
  c.strain_reference = strain_reference_;
  c.strain_rate = strain_rate_;
  c.law = law_;
  c.damping = damping_;
  c.friction = law_.mu > 0.0;
  return c;
}

GlobalQuantities Simulation::measure() const {
  GlobalQuantities g = compute_global(comm_, store_, samples_, analysis_context());
  g.max_overlap_ratio = comm_.max(force_report_.max_overlap_ratio);
  return g;
}

PolarDistribution Simulation::measure_polar() const {
  return compute_polar(comm_, store_, samples_, analysis_context());
}

std::vector<ParticleState> Simulation::gather_state() const {
  std::vector<ParticleState> mine(static_cast<size_t>(store_.n_owned));
  for (Index i = 0; i < store_.n_owned; ++i)
    mine[i] = {store_.gid[i], store_.radius[i], store_.pos[i], store_.v[i], store_.w[i], store_.f[i], store_.t[i]};
  int n = static_cast<int>(mine.size() * sizeof(ParticleState));
  std::vector<int> counts(static_cast<size_t>(comm_.size())), displs(counts.size());
  MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm_.raw());
  int total = 0;
  for (size_t r = 0; r < counts.size(); ++r) { displs[r] = total; total += counts[r]; }
  std::vector<ParticleState> all(static_cast<size_t>(total) / sizeof(ParticleState));
  MPI_Allgatherv(mine.data(), n, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE, comm_.raw());
  std::sort(all.begin(), all.end(), [](const ParticleState& a, const ParticleState& b) { return a.id < b.id; });
  return all;
}

}  // namespace pardem
