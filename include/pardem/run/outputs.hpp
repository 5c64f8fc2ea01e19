#pragma once
// The outputs of a running job and their schedule: the time series (one row every
// `output.every` steps of a phase and at its end), the polar distributions at the requested tau,
// particle snapshots every `output.snapshot_every` steps, and the particle files at phase ends.
// Columns: docs/output-files.md (declared once, in src/run/columns.cpp).
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "pardem/analysis/global_quantities.hpp"
#include "pardem/engine/engine.hpp"
#include "pardem/io/job.hpp"
#include "pardem/io/timeseries.hpp"
#include "pardem/run/box_driver.hpp"
#include "pardem/run/plan.hpp"

namespace pardem {

// One time-series row's inputs.
struct RowData {
  std::int64_t step;
  double t, tau;
  int phase;
  Vec3 L, L0, rate;
  const GlobalQuantities* g;
  const AxisControl* control;  // the phase's box driver's (no axis under stress control outside servo phases)
};

std::vector<io::Column> timeseries_columns();
std::vector<double> timeseries_row(const RowData& r);

class Outputs {
 public:
  // `enabled` false (tests): nothing is written. `polar`: the polar outputs' counters (in the
  // run's progress, for checkpoints).
  Outputs(const Comm& comm, const io::Job& job, std::string dir, bool enabled, PolarCounters& polar, Timers& timers);
  ~Outputs();

  // Collective. Creates the output directory and opens the time series (a restart continues the
  // file it left, from step `step`). `dt`, `tc_min`, `run_id`: attributes of a new file.
  void open(bool resuming, std::int64_t step, double dt, double tc_min, const std::string& run_id);

  // The schedule, for step kk (1-based) of a phase of `steps` steps.
  bool row_due(const io::PhaseSpec& ps, std::int64_t kk, std::int64_t steps) const;
  bool snapshot_due(std::int64_t kk) const;

  void row(const Engine& engine, size_t phase, double tau, const Vec3& rate, const Vec3& strain_reference,
           const GlobalQuantities& g, const AxisControl& control);
  void polar(const Engine& engine, size_t phase, double tau, const PolarDistribution& p);
  void snapshot(const Engine& engine, double tau);                 // collective
  void particles(const Engine& engine, const std::string& phase);  // collective; if output.particle_files

  const io::TimeSeriesWriter* series() const { return series_.get(); }
  const std::string& dir() const { return dir_; }

 private:
  void check_space() const;  // collective: Error(kExitWrite) if rank 0's file system is nearly full
  static constexpr double kTimeSeriesMinFree = 4e6;  // new chunks of every column: about 0.5 MB

  const Comm& comm_;
  const io::Job& job_;
  std::string dir_;
  bool enabled_;
  PolarCounters& polar_;
  Timers& timers_;
  std::unique_ptr<io::TimeSeriesWriter> series_;
};

// The state of one particle, gathered for comparisons between runs (by global id).
struct ParticleState {
  GlobalId id;
  double radius;
  FixedPos pos;
  Vec3 v, w, f, t;
};

// Collective: all particles, sorted by id, on every rank.
std::vector<ParticleState> gather_state(const Engine& engine);

}  // namespace pardem
