// The step loop: kick-drift, affine box change, one global decision (rebuild? blow-up? the
// caller's votes), halo, forces, kick. The only per-step collective is one max-reduction of six
// numbers.
#include "pardem/engine/engine.hpp"

#include <algorithm>
#include <climits>
#include <numeric>

#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/core/memory.hpp"
#include "pardem/integrate/verlet.hpp"

namespace pardem {

Engine::Engine(const Comm& comm, const EngineConfig& config, std::unique_ptr<Decomposition> decomposition,
               const Box& box, const Box& box_ref, std::vector<ParticleRow> rows, std::vector<HistoryRecord> records,
               EngineStart start)
    : comm_(comm),
      config_(config),
      cutoff_(2.0 * config.r_max + config.skin),
      dec_(std::move(decomposition)),
      box_(box),
      box_ref_(start == EngineStart::Resume ? box_ref : box) {
  halo_ = std::make_unique<Halo>(comm_, *dec_);
  list_.rolling = config_.law.rolling.on();  // (the list keeps rolling and torsion springs)
  total_particles_ = comm_.sum(static_cast<std::int64_t>(rows.size()));
  fill_store(std::move(rows));
  memory_mark("engine: rows in the store");
  if (start == EngineStart::Resume) {
    if (list_.rolling)
      records_ = records_to_owners<HistoryRecord>(records);
    else  // (compact from the start: the owners' copies were a restart's peak memory)
      pending_springs_ = records_to_owners<SpringRecord>(records);
    std::vector<HistoryRecord>().swap(records);
    records_pending_ = true;
  }
  memory_mark("engine: rows and records with their owners");
  // A checkpoint brings the keys, reference positions and forces of its step: reusing them (not
  // recomputing) is what makes a restart continue bit for bit.
  rebuild(start == EngineStart::Fresh, true);
  if (start == EngineStart::Fresh) evaluate_forces(true);  // forces at t = 0 start the integrator
}

Engine::~Engine() { finish_probe(); }  // (a reduction under way ends before its buffer)

void Engine::rebuild() { rebuild(true, true); }

void Engine::rebuild(bool new_keys, bool migrate) {
  if (list_.rolling) {
    rebuild_with(records_, new_keys, migrate);
    return;
  }
  // Without rolling resistance a rebuild carries compact records (SpringRecord, 40 bytes, not 72):
  // the contacts read with the rows or moved by a decomposition switch are converted first.
  std::vector<SpringRecord> springs;
  if (records_pending_) {
    springs = records_.empty() ? std::move(pending_springs_) : spring_records(records_);
    std::vector<HistoryRecord>().swap(records_);
    std::vector<SpringRecord>().swap(pending_springs_);
  }
  rebuild_with(springs, new_keys, migrate);
}

template <class R>
void Engine::rebuild_with(std::vector<R>& records, bool new_keys, bool migrate) {
  if (!records_pending_) {  // (after rows were read, `records` already holds their contacts)
    records.clear();
    extract_history(list_, store_, records);
  }
  // The list's history is in the records now, and build_pair_list makes a new list: freed here, it
  // is not held beside the records, their sort and the candidate pairs (a rebuild's peak memory).
  const bool rolling = list_.rolling;
  list_ = PairList{};
  list_.rolling = rolling;
  records_pending_ = false;
  store_.drop_ghosts();
  if (migrate) {
    ScopedTimer t(timers_, Section::Halo);
    halo_->migrate(store_, records);
  }
  ScopedTimer t(timers_, Section::Neighbors);
  if (new_keys) {
    for (Index i = 0; i < store_.n_owned; ++i) {
      store_.key[i] = spatial_key(store_.pos[i], store_.gid[i]);
      store_.pos_ref[i] = store_.pos[i];
    }
    box_ref_ = box_;
  }
  // Owned particles in key order: the force loop then walks memory in space order. (Not when
  // ownership is frozen: a minimiser's arrays keep their order; the sums do not depend on it.)
  if (migrate) {
    std::vector<Index> order(static_cast<size_t>(store_.n_owned));
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](Index a, Index b) { return store_.key[a] < store_.key[b]; });
    store_.permute_owned(order);
  }
  sort_unique(records);
  memory_mark("rebuild (records extracted, migrated and sorted)");

  std::array<double, 3> halo, begin, width;
  for (int a = 0; a < 3; ++a) {
    halo[a] = (cutoff_ + margin_) / box_.length(a);
    dec_->extent(a, begin[a], width[a]);
  }
  {
    ScopedTimer h(timers_, Section::Halo);
    halo_->build_ghosts(store_, halo);
  }
  CellGrid cells;  // read only by the list's build: not held between rebuilds
  build_cells(store_, box_, cutoff_, begin, width, halo, cells);
  NeighborStats stats;
  build_pair_list(store_, box_, cells, config_.skin, records, list_, stats);
  memory_mark("rebuild (list built, records still held)");
  std::vector<R>().swap(records);  // in the list now; extracted again at the next rebuild
  ++rebuilds_;
  measure_work();
}

void Engine::evaluate_forces(bool record) { forces(record, 0.0, false); }

// spring_dt: the time over which the tangential springs grow (dt in a step, 0 when the forces of
// the present state are evaluated without advancing it, e.g. at t = 0). kick: the step's closing
// kick with dt = spring_dt, fused into the force loop's last pass (compute_forces).
void Engine::forces(bool record, double spring_dt, bool kick, bool inspect) {
  {
    ScopedTimer t(timers_, Section::Halo);
    halo_->forward(store_, config_.kernel.friction);
  }
  ScopedTimer t(timers_, Section::Pair);
  // (room for the last evaluation's touching pairs and 2 % more: a step's new contacts do not
  // exceed that; before any evaluation, one per list entry)
  const size_t expected =
      pairs_evaluated_ > 0 ? static_cast<size_t>(force_report_.touching * 1.02) + 256 : list_.size();
  if (record) tally_.begin(store_, config_.law, std::min(expected, list_.size()));
  compute_forces(store_, list_, box_, config_.law, config_.damping, spring_dt, kick, config_.kernel, force_work_,
                 Recording{record ? &tally_ : nullptr, inspect}, force_report_, probe_now_ ? &probe_ : nullptr);
  if (probe_now_) reduce_probe();
  probe_now_ = false;
  tally_current_ = record;
  pairs_evaluated_ += static_cast<std::int64_t>(list_.size());
  work_max_sum_ += work_max_now_;
  work_mean_sum_ += work_mean_now_;
  pairs_touching_ += force_report_.touching;
}

void Engine::record_without_advancing() { forces(true, 0.0, false, true); }

void Engine::free_tally() {
  tally_.release();
  tally_current_ = false;
}

// Rebuild when a pair that was beyond a_i + a_j + skin at the last rebuild could now touch:
// two displacements plus the affine shrinkage of the gap (lambda = smallest length ratio).
bool Engine::rebuild_due(double max_displacement) const {
  double lambda = 1.0;
  for (int a = 0; a < 3; ++a) lambda = std::min(lambda, box_.length(a) / box_ref_.length(a));
  const double allowance = lambda * config_.skin - (1.0 - lambda) * 2.0 * config_.r_max;
  return 2.0 * max_displacement >= allowance;
}

StepVotes Engine::step(const Vec3& next_box, bool record, StepVotes votes) {
  const double dt = config_.dt;
  const bool rotation = config_.kernel.friction;
  MotionReport motion;
  {
    ScopedTimer t(timers_, Section::Integrate);
    const Box next(next_box);
    kick_drift(store_, box_, next, dt, rotation, motion, config_.integrator == Integrator::Predictor);
    box_ = next;  // affine: the fractional positions follow the box
  }
  // One reduction decides everything global: rebuild, blow-up, and the caller's votes.
  std::array<double, 6> red{motion.max_displacement, motion.max_step,        force_report_.max_overlap_ratio,
                            non_finite_ ? 1.0 : 0.0, votes.stop ? 1.0 : 0.0, votes.checkpoint ? 1.0 : 0.0};
  const std::array<double, 6> mine = red;  // (no allocation in the step loop)
  MPI_Allreduce(MPI_IN_PLACE, red.data(), static_cast<int>(red.size()), MPI_DOUBLE, MPI_MAX, comm_.raw());
  check_step(red, mine, motion.max_step);
  if (rebuild_due(red[0])) {
    rebuild(true, true);
    maybe_rebalance();
    work_worst_ = std::max(work_worst_, work_imbalance_now());
  }
  forces(record, dt, true);  // (the closing kick is timed with the forces)
  non_finite_ = !force_report_.finite;
  ++step_;
  time_ += dt;
  return {red[4] > 0, red[5] > 0};
}

std::vector<std::pair<const char*, std::int64_t>> Engine::memory() const {
  auto b = [](size_t n) { return static_cast<std::int64_t>(n); };
  return {{"store", b(store_.bytes())}, {"pair list", b(list_.bytes())},    {"force scratch", b(force_work_.bytes())},
          {"tally", b(tally_.bytes())}, {"history", b(bytes_of(records_))}, {"halo", b(halo_->bytes())}};
}

void Engine::watch_stress(bool on) {
  finish_probe();
  watch_stress_ = on;
  probe_now_ = probe_.stiffness = false;
  stress_diagonal_ = Vec3::Constant(NAN);
  stiffness_ = Mat3::Constant(NAN);
  const auto& law = config_.law;
  probe_.kn = law.kn;
  probe_.kt = law.mu > 0 ? law.kt : 0.0;
  // |f_a d_a| <= |f| |d| < 2 sqrt(1 + mu^2) kn r_max^2 for overlaps below r_max (max_overlap <= 1),
  // and |k_ab| <= (kn + 2 kt) |d|^2 <= 4 (kn + 2 kt) r_max^2: each at 2^42 after scaling, 32 times
  // below the probe's limit 2^47 (forces/stress_probe.cpp), room for dashpots. Hertz-Mindlin: kn and
  // kt are the tangent stiffnesses' bounds (f_n <= (2/3) S_n delta), the lanes give their own.
  const contact::Stiffness bound = contact::stiffness_bound(law, config_.r_max);
  const double kt_bound = law.mu > 0 ? bound.kt : 0.0;
  const double r2 = config_.r_max * config_.r_max;
  const double force = 2.0 * std::sqrt(1.0 + law.mu * law.mu) * bound.kn * r2;
  const double stiff = 4.0 * (bound.kn + 2.0 * kt_bound) * r2;
  probe_.scale = std::ldexp(1.0, 42 - std::ilogb(force) - 1);
  probe_.stiffness_scale = std::ldexp(1.0, 42 - std::ilogb(stiff) - 1);
}

// The probe's integers summed over ranks: each 128-bit sum as a high part (bits 32 and up) and a
// low part (bits 0-31), both int64 sums (exact for sums below 2^94 and fewer than 2^31 ranks).
// Started here, finished by the first read (finish_probe).
void Engine::reduce_probe() {
  finish_probe();
  ProbeReduction& r = probe_reduction_;
  r.n = probe_.stiffness ? 9 : 3;
  for (int k = 0; k < r.n; ++k) {
    const ProbeSum v = k < 3 ? probe_.sum[k] : probe_.stiff[k - 3];
    r.parts[2 * k] = static_cast<std::int64_t>(v >> 32);
    r.parts[2 * k + 1] = static_cast<std::int64_t>(v & 0xffffffff);
  }
  r.parts[2 * r.n] = probe_.overflow ? 1 : 0;
  r.volume = box_.volume();
  MPI_Iallreduce(MPI_IN_PLACE, r.parts.data(), 2 * r.n + 1, MPI_INT64_T, MPI_SUM, comm_.raw(), &r.request);
  probe_.stiffness = false;  // (one evaluation per request)
}

void Engine::finish_probe() const {
  ProbeReduction& r = probe_reduction_;
  if (r.request == MPI_REQUEST_NULL) return;
  MPI_Wait(&r.request, MPI_STATUS_IGNORE);
  const int n = r.n;
  auto value = [&](int k, double scale) {
    const ProbeSum total =
        static_cast<ProbeSum>(r.parts[2 * k]) * (static_cast<ProbeSum>(1) << 32) + r.parts[2 * k + 1];
    return r.parts[2 * n] ? NAN : static_cast<double>(total) / scale / r.volume;
  };
  for (int a = 0; a < 3; ++a) stress_diagonal_[a] = value(a, probe_.scale);
  if (n < 9) return;
  static constexpr int kA[6] = {0, 1, 2, 0, 0, 1}, kB[6] = {0, 1, 2, 1, 2, 2};
  for (int c = 0; c < 6; ++c)
    stiffness_(kA[c], kB[c]) = stiffness_(kB[c], kA[c]) = value(3 + c, probe_.stiffness_scale);
}

// The blow-up checks of a step, on the reduced numbers (red) and this rank's (mine).
void Engine::check_step(const std::array<double, 6>& red, const std::array<double, 6>& mine, double max_step) {
  const double dt = config_.dt, tc = config_.tc_min, skin = config_.skin;
  if (red[3] > 0) {
    std::string msg;
    if (non_finite_) {
      const Index i = first_non_finite(store_);
      const Vec3 x = box_.position(store_.pos[i]);
      msg = format(
          "non-finite state after step %lld (t = %.6g): particle %u at (%.6g, %.6g, %.6g) has "
          "v = (%.4g, %.4g, %.4g), f = (%.4g, %.4g, %.4g); dt = %.4g = tc_min / %.4g",
          static_cast<long long>(step_), time_, store_.gid[i], x[0], x[1], x[2], store_.v[i][0], store_.v[i][1],
          store_.v[i][2], store_.force(i)[0], store_.force(i)[1], store_.force(i)[2], dt, tc / dt);
    }
    stop_numerical(non_finite_, msg);
  }
  if (red[2] > config_.max_overlap) {
    const auto& r = force_report_;
    stop_numerical(mine[2] == red[2],
                   format("overlap too large at step %lld (t = %.6g): particles %u and %u overlap by "
                          "%.4g = %.4g of the smaller radius (limit safety.max_overlap = %.4g); "
                          "dt = %.4g = tc_min / %.4g. Causes: a time step too large for the "
                          "velocities, compression too fast or too far for kn, or a bad insertion",
                          static_cast<long long>(step_), time_, r.worst_a, r.worst_b, r.worst_delta,
                          r.max_overlap_ratio, config_.max_overlap, dt, tc / dt));
  }
  if (red[1] > skin) {
    stop_numerical(mine[1] == red[1],
                   format("particle %u moved %.4g in one step at step %lld (t = %.6g), more than the "
                          "neighbor skin %.4g (speed %.4g > skin/dt = %.4g): contacts would be "
                          "missed or tunnelled through. dt = %.4g = tc_min / %.4g",
                          fastest_particle(store_, dt), max_step, static_cast<long long>(step_), time_, skin,
                          max_step / dt, skin / dt, dt, tc / dt));
  }
}

// The diagnosis of the rank that found the problem goes to every rank; the handler (an
// emergency checkpoint) runs on the state as it is, on every rank (the decision was collective).
void Engine::stop_numerical(bool mine, const std::string& message) {
  int who = mine ? comm_.rank() : INT_MAX;
  MPI_Allreduce(MPI_IN_PLACE, &who, 1, MPI_INT, MPI_MIN, comm_.raw());
  int n = comm_.rank() == who ? static_cast<int>(message.size()) : 0;
  MPI_Bcast(&n, 1, MPI_INT, who, comm_.raw());
  std::string text = comm_.rank() == who ? message : std::string(static_cast<size_t>(n), ' ');
  MPI_Bcast(text.data(), n, MPI_CHAR, who, comm_.raw());
  if (blowup_handler_) text += blowup_handler_();
  throw NumericalError("numerical blow-up: " + text);
}

}  // namespace pardem
