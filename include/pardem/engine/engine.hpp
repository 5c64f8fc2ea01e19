#pragma once
// One rank's DEM state (particles, pair list and contact history, cells, decomposition, halo,
// box, contact law) and the operations on it: set the box, advance one step, evaluate forces
// (with exact sums of the elastic energy and the virial when asked), rebuild when needed, owned
// rows in and out. It writes no files, knows no phases and handles no signals: the drivers in
// run/ do (docs/architecture.md).
//
// Collective calls (every rank of the communicator, in the same order) are marked so.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "pardem/analysis/contact_tally.hpp"
#include "pardem/box/box.hpp"
#include "pardem/core/timer.hpp"
#include "pardem/decomposition/decomposition.hpp"
#include "pardem/forces/forces.hpp"
#include "pardem/halo/halo.hpp"
#include "pardem/neighbors/pair_list.hpp"
#include "pardem/parallel/comm.hpp"
#include "pardem/particles/history_record.hpp"
#include "pardem/particles/particle_row.hpp"
#include "pardem/particles/particle_store.hpp"
#include "pardem/particles/row_source.hpp"

namespace pardem {

enum class Integrator {
  Predictor,  // dissipative forces from the predicted full-step velocity (second order)
  HalfStep    // from the half-step velocity, as LAMMPS and LIGGGHTS (first order)
};

struct EngineConfig {
  contact::LawParams law;
  BackgroundDamping damping;
  KernelChoice kernel;
  Integrator integrator = Integrator::Predictor;
  double dt = 0.0;
  double skin = 0.0;         // Verlet skin (length)
  double r_max = 0.0;        // largest radius of all particles: the cutoff is 2 r_max + skin
  double max_overlap = 0.6;  // blow-up: delta / min(a_i, a_j) above this stops the run
  double tc_min = 0.0;       // contact time of the lightest pair (only in diagnoses)
  // Rebalance (a decomposition that can: METIS) at a rebuild of the step loop when the largest
  // pair list over ranks exceeds this times the mean (0: never).
  double rebalance_threshold = 0.0;
};

// Flags any rank may raise for the caller in the step's one reduction (a signal arrived, a
// wall-time checkpoint is due); the engine only carries them.
struct StepVotes {
  bool stop = false;
  bool checkpoint = false;
};

// Sums over every touching contact of the last recorded evaluation, exact over all ranks (the
// same bits on any rank count).
struct ContactSums {
  double elastic_normal = 0.0;  // sum kn delta^2 / 2
  Mat3 virial = Mat3::Zero();   // sum f_c (x) d_c (force on the lower-key particle, branch)
  std::int64_t contacts = 0;
};

// How the engine starts from its rows.
enum class EngineStart {
  Fresh,  // compute keys and rebuild references, then the forces of the state (t = 0)
  Resume  // the rows carry keys, references and forces of their step (a checkpoint): keep them,
          // so that the run continues bit for bit
};

class Engine {
 public:
  // Collective. `rows`: this rank's share of the particles (ids 0..N-1 over all ranks, on any
  // rank); `records`: contact histories (each on any rank, duplicates allowed). Both go to the
  // owners under `decomposition`; `box_ref` is the box of the rows' last rebuild (Resume).
  Engine(const Comm& comm, const EngineConfig& config, std::unique_ptr<Decomposition> decomposition, const Box& box,
         const Box& box_ref, std::vector<ParticleRow> rows, std::vector<HistoryRecord> records, EngineStart start);
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  // --- time stepping (collective) ---------------------------------------------------------
  // One step to the box lengths `next` (affine: the fractional positions follow the box):
  // kick-drift, one max-reduction of six numbers (the engine's four and the caller's two
  // votes), rebuild if needed, forces (their contacts tallied for the analysis when `record`),
  // kick. Returns the
  // votes of all ranks. A blow-up throws NumericalError after calling the blow-up handler.
  StepVotes step(const Vec3& next, bool record, StepVotes votes = {});
  // Forces of the present state (springs not advanced), tallied for the analysis when `record`.
  void evaluate_forces(bool record);
  // The present state's contacts tallied for the analysis, leaving forces, torques, springs and
  // contact states untouched (a state read from a checkpoint continues exactly as it would have).
  void record_without_advancing();
  // Exact sums of the last recorded evaluation (evaluate_forces(true) or step(.., true)).
  ContactSums contact_sums() const;
  // A stress servo's probe. watch_stress(true) readies it; request_probe() makes the next force
  // evaluation sum the diagonal of the contact virial exactly (forces/forces.hpp StressProbe;
  // one more reduction, of 7 integers, or 19 with the stiffness), and contact_stress_diagonal()
  // is then sigma_aa = (1/V) sum f_a d_a of that evaluation (compression positive, contact part
  // only); with `stiffness`, contact_stiffness() is the affine C_ab = d sigma_aa / d eps_bb.
  // Evaluations without a request cost nothing. The reduction is non-blocking: it completes when
  // either accessor is first called (on every rank, in the same order), so a caller that reads a
  // step later overlaps it with that step instead of adding a synchronisation point.
  void watch_stress(bool on);
  bool watching_stress() const { return watch_stress_; }
  void request_probe(bool stiffness) {
    probe_now_ = watch_stress_;
    probe_.stiffness = watch_stress_ && stiffness;
  }
  Vec3 contact_stress_diagonal() const {  // NaN before the first probe
    finish_probe();
    return stress_diagonal_;
  }
  Mat3 contact_stiffness() const {  // NaN before the first with stiffness
    finish_probe();
    return stiffness_;
  }
  // Migration, ghosts, keys and pair list now (at the same step on every rank).
  void rebuild();
  // Moves every particle to its owner under `next` and rebuilds (at the same step on every rank).
  void switch_decomposition(std::unique_ptr<Decomposition> next);
  // Called, collectively, when a blow-up is found, before NumericalError is thrown; returns text
  // appended to the diagnosis (e.g. where the emergency checkpoint went).
  void set_blowup_handler(std::function<std::string()> handler) { blowup_handler_ = std::move(handler); }
  // Marks this rank's state as not finite: the next step stops the run with a diagnosis (a test
  // hook of the drivers injects faults through this).
  void mark_non_finite() { non_finite_ = true; }

  // --- seams for a minimiser (ownership frozen between migrate() calls) -------------------
  // Owned particles, in the engine's order (stable until the next migrating rebuild): ids and
  // real coordinates / forces as n_owned x 3 arrays.
  std::vector<GlobalId> owned_ids() const;
  std::vector<double> owned_positions() const;
  std::vector<double> owned_forces() const;
  void set_owned_positions(const std::vector<double>& x);  // real coordinates, wrapped into the box
  void displace_owned(const std::vector<double>& dx);
  // Collective: ghosts follow the owned particles; the pair list is rebuilt, without migration,
  // when the displacements since the last rebuild ask for it. Then evaluate_forces as needed.
  void refresh();
  // Collective: a full rebuild with migration (between outer iterations of a minimiser).
  void migrate() { rebuild(); }
  // While ownership is frozen, owned particles may move up to `d` (length) from where they were
  // at the last migration: ghost layers and cell grids are grown by d, so every pair within the
  // cutoff is still seen (0: the normal layer). Takes effect at the next rebuild.
  void set_ownership_margin(double d) { margin_ = d; }
  double ownership_margin() const { return margin_; }

  // --- rows in and out -----------------------------------------------------------------------
  // The owned rows and each touching contact of the present list once over all ranks (by the
  // rank that owns its lower-id particle, oriented from that id), by window of ids, for a
  // checkpoint: valid until the next step.
  std::unique_ptr<RowSource> row_source() const;

  // --- state ---------------------------------------------------------------------------------
  const Comm& comm() const { return comm_; }
  const EngineConfig& config() const { return config_; }
  const Box& box() const { return box_; }
  const Box& box_ref() const { return box_ref_; }
  void set_box(const Vec3& lengths) { box_ = Box(lengths); }  // affine, between steps
  const ParticleStore& store() const { return store_; }
  ParticleStore& store() { return store_; }
  const PairList& pairs() const { return list_; }
  const Decomposition& decomposition() const { return *dec_; }
  const Halo& halo() const { return *halo_; }
  // The contacts of the last recording evaluation (analysis/contact_tally.hpp), and whether they
  // are of the present state.
  const ContactTally& tally() const { return tally_; }
  bool tally_current() const { return tally_current_; }
  void free_tally();  // after its output step: it would add to a checkpoint's peak memory
  // Keep each tallied contact's whole sample too (snapshots), from the next recording evaluation.
  void keep_samples(bool on) { tally_.keep_samples(on); }
  const ForceReport& force_report() const { return force_report_; }
  double cutoff() const { return cutoff_; }
  std::int64_t total_particles() const { return total_particles_; }
  double time() const { return time_; }
  std::int64_t step_count() const { return step_; }
  void set_clock(std::int64_t step, double time) {
    step_ = step;
    time_ = time;
  }
  std::int64_t rebuilds() const { return rebuilds_; }
  std::int64_t work() const { return static_cast<std::int64_t>(list_.size()); }  // this rank's pair-list entries
  // Max over ranks / mean of the force-loop work (pair-list entries), summed over the force
  // evaluations so far (what a step-synchronous run waits for), and at the last rebuild.
  double work_imbalance() const;
  double work_imbalance_now() const;
  double work_imbalance_worst() const { return work_worst_; }  // the largest at a rebuild of the step loop
  std::int64_t rebalances() const { return rebalances_; }
  double rebalance_seconds() const { return rebalance_seconds_; }  // repartitions + moves + rebuilds (max over ranks)
  std::int64_t particles_moved() const;  // collective: by decomposition switches, over all ranks
  std::int64_t pairs_evaluated() const { return pairs_evaluated_; }
  std::int64_t pairs_touching() const { return pairs_touching_; }
  Timers& timers() { return timers_; }
  const Timers& timers() const { return timers_; }
  // Bytes this rank's structures hold now, by structure (capacities; the final report's memory
  // account, docs/performance.md "Memory").
  std::vector<std::pair<const char*, std::int64_t>> memory() const;

 private:
  void rebuild(bool new_keys, bool migrate);
  template <class R>  // HistoryRecord (rolling springs) or SpringRecord
  void rebuild_with(std::vector<R>& records, bool new_keys, bool migrate);
  void move_to(std::unique_ptr<Decomposition> next);
  void measure_work();
  void reduce_probe();
  void finish_probe() const;  // waits for reduce_probe()'s reduction, if one is under way
  void maybe_rebalance();
  void forces(bool record, double spring_dt, bool kick, bool inspect = false);
  bool rebuild_due(double max_displacement) const;
  void check_step(const std::array<double, 6>& red, const std::array<double, 6>& mine, double max_step);
  [[noreturn]] void stop_numerical(bool mine, const std::string& message);
  void fill_store(std::vector<ParticleRow>&& rows);
  template <class R>  // HistoryRecord, or SpringRecord without rolling resistance
  std::vector<R> records_to_owners(const std::vector<HistoryRecord>& records) const;

  const Comm& comm_;
  EngineConfig config_;
  double cutoff_ = 0.0;
  double margin_ = 0.0;  // set_ownership_margin
  std::unique_ptr<Decomposition> dec_;
  std::unique_ptr<Halo> halo_;
  Box box_, box_ref_;
  ParticleStore store_;
  PairList list_;
  std::vector<HistoryRecord> records_;
  bool records_pending_ = false;  // records_ holds contacts read with the rows (first rebuild)
  std::vector<SpringRecord> pending_springs_;  // ... or these, without rolling resistance
  ContactTally tally_;
  bool tally_current_ = false;  // tally_ is of the present state
  ForceReport force_report_;
  ForceWorkspace force_work_;  // the force loop's packed records (scratch)
  bool watch_stress_ = false;
  bool probe_now_ = false;  // request_probe(): the next force evaluation
  StressProbe probe_;
  // The probe's reduction under way (reduce_probe -> finish_probe): its buffer and what it sums.
  struct ProbeReduction {
    MPI_Request request = MPI_REQUEST_NULL;
    std::array<std::int64_t, 19> parts{};
    int n = 0;  // 3 sums, or 9 with the stiffness
    double volume = 0;
  };
  mutable ProbeReduction probe_reduction_;
  mutable Vec3 stress_diagonal_ = Vec3::Constant(NAN);
  mutable Mat3 stiffness_ = Mat3::Constant(NAN);
  bool non_finite_ = false;
  std::function<std::string()> blowup_handler_;
  std::int64_t total_particles_ = 0;
  double time_ = 0.0;
  std::int64_t step_ = 0, rebuilds_ = 0;
  std::int64_t pairs_evaluated_ = 0, pairs_touching_ = 0;  // summed over evaluations (this rank)
  double work_max_now_ = 0.0, work_mean_now_ = 0.0;        // at the last rebuild (all ranks)
  double work_max_sum_ = 0.0, work_mean_sum_ = 0.0;        // summed over evaluations
  double work_worst_ = 1.0;                                // the largest at a step-loop rebuild
  std::int64_t rebalances_ = 0, moved_ = 0;
  double rebalance_seconds_ = 0.0;
  Timers timers_;
};

}  // namespace pardem
