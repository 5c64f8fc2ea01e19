// The outputs of a running job: time-series rows and polar groups, snapshots, particle files.
#include "pardem/run/outputs.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/io/checkpoint.hpp"
#include "pardem/io/particle_file.hpp"
#include "pardem/io/snapshot.hpp"
#include "pardem/run/checkpointer.hpp"

namespace pardem {

Outputs::Outputs(const Comm& comm, const io::Job& job, std::string dir, bool enabled, PolarCounters& polar,
                 Timers& timers)
    : comm_(comm), job_(job), dir_(std::move(dir)), enabled_(enabled), polar_(polar), timers_(timers) {}

Outputs::~Outputs() = default;

void Outputs::open(bool resuming, std::int64_t step, double dt, double tc_min, const std::string& run_id) {
  if (enabled_ && comm_.root()) {
    std::error_code ec;
    std::filesystem::create_directories(dir_, ec);
    if (ec) throw Error("cannot create output directory " + dir_ + ": " + ec.message());
  }
  if (!enabled_ || !job_.output.timeseries) return;
  const std::string path = dir_ + "/timeseries.h5";
  if (comm_.root()) {
    // A restart continues the file it left (rows after its step are dropped); otherwise a new one.
    series_ = std::make_unique<io::TimeSeriesWriter>(path, timeseries_columns(), resuming, step);
    if (!resuming || series_->rows() == 0) {
      series_->write_attribute("job_text", job_.text);
      series_->write_attribute("job_overrides", overrides_text(job_));
      series_->write_attribute("job_file", job_.file);
      series_->write_attribute("run_id", run_id);
      series_->write_attribute("version", PARDEM_VERSION);
      series_->write_attribute("dt", dt);
      series_->write_attribute("tc_min", tc_min);
      series_->write_attribute("ranks", double(comm_.size()));
    }
    polar_.index = series_->polar_groups();
  }
  MPI_Bcast(&polar_.index, 1, MPI_INT, 0, comm_.raw());
  // A restart at a phase start whose polar distribution the interrupted run had already written
  // (after the checkpoint, at the same step) does not write it twice.
  double polar_here[2] = {-1, 0};
  if (comm_.root() && resuming) {
    polar_here[0] = series_->last_polar_step();
    polar_here[1] = series_->last_polar_tau();
  }
  MPI_Bcast(polar_here, 2, MPI_DOUBLE, 0, comm_.raw());
  if (polar_here[0] == static_cast<double>(step)) polar_.last_tau = polar_here[1];
}

bool Outputs::row_due(const io::PhaseSpec& ps, std::int64_t kk, std::int64_t steps) const {
  const long every = ps.output_every > 0 ? ps.output_every : job_.output.every;
  return kk % every == 0 || kk == steps;
}

// Counted per phase, like the rows: with snapshot_every a multiple of the row cadence every
// snapshot has its time-series row (tools/pardem-recompute compares them).
bool Outputs::snapshot_due(std::int64_t kk) const {
  return job_.output.snapshot_every > 0 && kk % job_.output.snapshot_every == 0;
}

// Collective, before rank 0 writes to the time series: a nearly full file system stops every rank
// cleanly (exit 6) before HDF5 fails a write (Debian 12's HDF5 then loses rows silently and
// crashes at exit). Test hook PARDEM_TEST_NO_SPACE_CHECK=1 skips it, as for checkpoints.
void Outputs::check_space() const {
  if (!enabled_ || !job_.output.timeseries) return;  // (the same on every rank)
  double avail = -1;
  if (series_ && !std::getenv("PARDEM_TEST_NO_SPACE_CHECK")) avail = io::free_bytes(series_->path());
  MPI_Bcast(&avail, 1, MPI_DOUBLE, 0, comm_.raw());
  if (avail >= 0 && avail < kTimeSeriesMinFree)
    throw Error(format("time series %s/timeseries.h5: the file system has %.0f kB free, less than the %.0f kB a "
                       "time-series write may need (ENOSPC ahead): stopped before a write fails; the rows so far and "
                       "the newest checkpoint are kept",
                       dir_.c_str(), avail / 1e3, kTimeSeriesMinFree / 1e3),
                kExitWrite);
}

void Outputs::row(const Engine& engine, size_t phase, double tau, const Vec3& rate, const Vec3& strain_reference,
                  const GlobalQuantities& g, const AxisControl& control) {
  check_space();
  if (!series_) return;
  ScopedTimer t(timers_, Section::IO);
  const RowData r{engine.step_count(),    engine.time(),    tau,  static_cast<int>(phase),
                  engine.box().lengths(), strain_reference, rate, &g, &control};
  series_->append(timeseries_row(r));
}

void Outputs::polar(const Engine& engine, size_t phase, double tau, const PolarDistribution& p) {
  polar_.last_tau = tau;  // on every rank: it decides whether the next (collective) measurement runs
  check_space();
  // Counted on every rank: the checkpoint writes it as a collective attribute, which must have
  // the same value everywhere (it was counted on rank 0 only).
  const int index = polar_.index++;
  if (!series_) return;
  ScopedTimer t(timers_, Section::IO);
  auto vec = [](const auto& a) { return std::vector<double>(a.begin(), a.end()); };
  series_->write_polar(
      index, {{"tau", tau}, {"t", engine.time()}, {"step", double(engine.step_count())}, {"phase", double(phase)}},
      {{"theta", vec(p.theta)},
       {"count", vec(p.count)},
       {"density", vec(p.density)},
       {"mean_fn", vec(p.mean_fn)},
       {"mean_mobilization", vec(p.mean_mobilization)}});
}

void Outputs::particles(const Engine& engine, const std::string& phase) {
  if (!enabled_ || !job_.output.particle_files) return;
  ScopedTimer t(timers_, Section::IO);
  const auto all = gather_state(engine);  // every rank: simple, and only at phase ends
  if (!comm_.root()) return;
  const Box& box = engine.box();
  io::ParticleSet set;
  set.box = box.lengths();
  set.particles.resize(all.size());
  for (size_t k = 0; k < all.size(); ++k) {
    auto& r = set.particles[k];
    r.id = all[k].id;
    r.radius = all[k].radius;
    r.x = box.position(all[k].pos);
    r.v = all[k].v;
    r.w = all[k].w;
  }
  io::write_particle_csv(dir_ + "/particles-" + phase + ".csv", set);
}

void Outputs::snapshot(const Engine& engine, double tau) {
  if (!enabled_) return;
  ScopedTimer timer(timers_, Section::IO);
  const ParticleStore& s = engine.store();
  const Box& box = engine.box();
  const std::vector<int>& contacts = engine.tally().contacts_of_owned();
  std::vector<io::SnapshotRow> rows(static_cast<size_t>(s.n_owned));
  for (Index i = 0; i < s.n_owned; ++i) {
    io::SnapshotRow& r = rows[static_cast<size_t>(i)];
    r.id = s.gid[i];
    r.contacts = contacts[static_cast<size_t>(i)];
    const Vec3 x = box.position(s.pos[i]);
    r.radius = s.radius[i];
    r.mass = s.mass[i];
    for (int a = 0; a < 3; ++a) {
      r.x[a] = x[a];
      r.v[a] = s.v[i][a];
      r.w[a] = s.w[i][a];
      r.f[a] = s.force(i)[a];
    }
  }
  // Each contact once (by the rank owning its lower-key particle, as the analysis counts it),
  // oriented from the lower id.
  std::vector<io::SnapshotContact> cs;
  for (const ContactSample& c : engine.tally().samples()) {  // (those this rank counts: lo owned)
    const bool flip = s.gid[c.lo] > s.gid[c.hi];
    io::SnapshotContact k;
    k.a = flip ? s.gid[c.hi] : s.gid[c.lo];
    k.b = flip ? s.gid[c.lo] : s.gid[c.hi];
    k.fn = c.fn;
    k.sliding = c.sliding;
    for (int a = 0; a < 3; ++a) {
      k.branch[a] = flip ? -c.d[a] : c.d[a];
      k.ft[a] = flip ? -c.ft[a] : c.ft[a];
    }
    cs.push_back(k);
  }
  io::SnapshotInfo info;
  info.step = engine.step_count();
  info.time = engine.time();
  info.tau = tau;
  info.mu = engine.config().law.mu;
  info.kn = engine.config().law.kn;
  info.kt = engine.config().law.kt;
  info.box = box.lengths();
  info.particles = engine.total_particles();
  io::write_snapshot(comm_, dir_, info, rows, cs);
}

std::vector<ParticleState> gather_state(const Engine& engine) {
  const ParticleStore& s = engine.store();
  const Comm& comm = engine.comm();
  std::vector<ParticleState> mine(static_cast<size_t>(s.n_owned));
  for (Index i = 0; i < s.n_owned; ++i)
    mine[i] = {s.gid[i], s.radius[i], s.pos[i], s.v[i], s.w[i], s.force(i), s.torque(i)};
  int n = static_cast<int>(mine.size() * sizeof(ParticleState));
  std::vector<int> counts(static_cast<size_t>(comm.size())), displs(counts.size());
  MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm.raw());
  int total = 0;
  for (size_t r = 0; r < counts.size(); ++r) {
    displs[r] = total;
    total += counts[r];
  }
  std::vector<ParticleState> all(static_cast<size_t>(total) / sizeof(ParticleState));
  MPI_Allgatherv(mine.data(), n, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE, comm.raw());
  std::sort(all.begin(), all.end(), [](const ParticleState& a, const ParticleState& b) { return a.id < b.id; });
  return all;
}

}  // namespace pardem
