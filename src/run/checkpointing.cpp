// Checkpoints of a running simulation (written at phase ends, periodically, on a signal), the
// measurement of a state read from one, and particle snapshots for viewing.
#include <dirent.h>

#include <algorithm>
#include <cstdio>
#include <utility>

#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/io/snapshot.hpp"
#include "pardem/run/simulation.hpp"
#include "signals.hpp"

namespace pardem {

// The --set overrides of this run, one per line: with job_text they say what was really run.
std::string Simulation::overrides_text() const {
  std::string s;
  for (const auto& o : job_.overrides) s += o + "\n";
  return s;
}

io::CheckpointIO Simulation::write_checkpoint(const std::string& path, size_t phase, std::int64_t phase_step) {
  ScopedTimer timer(timers_, Section::IO);
  std::vector<io::ParticleRow> rows(static_cast<size_t>(store_.n_owned));
  for (Index i = 0; i < store_.n_owned; ++i) {
    io::ParticleRow& r = rows[static_cast<size_t>(i)];
    r.id = store_.gid[i];
    r.pos = store_.pos[i];
    r.pos_ref = store_.pos_ref[i];
    r.key = store_.key[i];
    r.radius = store_.radius[i];
    r.mass = store_.mass[i];
    r.inertia = store_.inertia[i];
    for (int a = 0; a < 3; ++a) {
      r.v[a] = store_.v[i][a];
      r.w[a] = store_.w[i][a];
      r.f[a] = store_.f[i][a];
      r.t[a] = store_.t[i][a];
    }
  }
  // Each touching contact once: by the rank that owns its lower-id particle.
  std::vector<HistoryRecord> records;
  for (size_t k = 0; k < list_.size(); ++k) {
    if (!(list_.state[k] & kTouching)) continue;
    const Index lo = list_.lo[k], hi = list_.hi[k];
    const Index a = store_.gid[lo] < store_.gid[hi] ? lo : hi;
    if (!store_.owned(a)) continue;
    HistoryRecord r;
    r.a = store_.gid[a];
    r.b = store_.gid[a == lo ? hi : lo];
    r.xi = a == lo ? list_.xi[k] : Vec3(-list_.xi[k]);
    r.state = list_.state[k];
    records.push_back(r);
  }
  io::RunState st;
  st.step = step_;
  st.time = time_;
  st.phase = static_cast<std::int64_t>(phase);
  st.phase_step = phase_step;
  st.phase_name = phase < job_.phases.size() ? job_.phases[phase].name : "";
  // tau at this step: of the phase that continues, or of the deform phase that just ended.
  const size_t tp = phase_step > 0 || phase == 0 ? phase : phase - 1;
  if (tp < job_.phases.size() && job_.phases[tp].kind == io::PhaseKind::Deform) {
    const auto& ps = job_.phases[tp];
    st.tau = phase_step > 0 ? std::min(ps.tau_begin + static_cast<double>(phase_step) * derived_.dt / ps.period, ps.tau_end)
                            : ps.tau_end;
  }
  st.box = box_.lengths();
  st.box_ref = box_ref_.lengths();
  st.phase_box = phase_step > 0 ? phase_box_ : box_.lengths();  // a new phase would begin here
  st.strain_reference = strain_reference_;
  st.has_strain_reference = has_reference_;
  st.rng = rng_state_;
  st.steps_done = steps_done_;
  st.polar_index = polar_index_;
  st.last_polar_tau = last_polar_tau_;
  st.max_inertial = max_inertial_;
  st.dt = derived_.dt;
  st.job_text = job_.text;
  st.job_overrides = overrides_text();
  st.job_file = job_.file;
  last_write_ = io::write_checkpoint(comm_, path, st, std::move(rows), std::move(records));
  last_checkpoint_ = path;
  wall_last_checkpoint_ = wall_seconds();
  return last_write_;
}

void Simulation::periodic_checkpoint(size_t phase, std::int64_t phase_step, const char* why) {
  if (!opt_.write_files) return;
  const std::string dir = output_dir();
  const std::string path = dir + format("/checkpoint-step%012lld.h5", static_cast<long long>(step_));
  write_checkpoint(path, phase, phase_step);
  if (!opt_.quiet)
    log_info(format("checkpoint %s (%s, %.1f MB, %.3f s)", path.c_str(), why, last_write_.bytes / 1e6, last_write_.seconds));
  if (!comm_.root()) return;
  // Keep the newest `keep` periodic checkpoints (names sort by step).
  std::vector<std::string> periodic;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) {
      const std::string n = e->d_name;
      if (n.rfind("checkpoint-step", 0) == 0 && n.size() > 3 && n.substr(n.size() - 3) == ".h5") periodic.push_back(n);
    }
    closedir(d);
  }
  std::sort(periodic.begin(), periodic.end());
  for (size_t k = 0; k + static_cast<size_t>(job_.checkpoint.keep) < periodic.size(); ++k)
    std::remove((dir + "/" + periodic[k]).c_str());
}

void Simulation::throw_interrupted() {
  const int sig = pending_signal_number();
  throw Error(format("stopped by signal %d (%s) at step %lld after writing %s; continue with: "
                     "mpirun -np %d pardem-mpi %s --restart %s",
                     sig, sig == 15 ? "SIGTERM" : (sig == 10 ? "SIGUSR1" : "signal"),
                     static_cast<long long>(step_), last_checkpoint_.c_str(), comm_.size(),
                     job_.file.c_str(), last_checkpoint_.c_str()),
              kExitInterrupted);
}

// Forces of the present state, recorded for the analysis, without changing anything that the
// next step uses: forces, torques and springs are put back (a state read from a checkpoint must
// continue exactly as it would have).
void Simulation::measure_without_advancing() {
  const std::vector<Vec3> f = store_.f, t = store_.t, xi = list_.xi;
  const std::vector<std::uint8_t> state = list_.state;
  forces(true, 0.0);
  store_.f = f;
  store_.t = t;
  list_.xi = xi;
  list_.state = state;
}

void Simulation::write_snapshot() {
  if (!opt_.write_files) return;
  ScopedTimer timer(timers_, Section::IO);
  std::vector<int> contacts(static_cast<size_t>(store_.n_owned), 0);
  for (const ContactSample& c : samples_) {
    if (store_.owned(c.lo)) ++contacts[static_cast<size_t>(c.lo)];
    if (store_.owned(c.hi)) ++contacts[static_cast<size_t>(c.hi)];
  }
  std::vector<io::SnapshotRow> rows(static_cast<size_t>(store_.n_owned));
  for (Index i = 0; i < store_.n_owned; ++i) {
    io::SnapshotRow& r = rows[static_cast<size_t>(i)];
    r.id = store_.gid[i];
    r.contacts = contacts[static_cast<size_t>(i)];
    const Vec3 x = box_.position(store_.pos[i]);
    r.radius = store_.radius[i];
    r.mass = store_.mass[i];
    for (int a = 0; a < 3; ++a) {
      r.x[a] = x[a];
      r.v[a] = store_.v[i][a];
      r.w[a] = store_.w[i][a];
      r.f[a] = store_.f[i][a];
    }
  }
  // Each contact once (by the rank owning its lower-key particle, as the analysis counts it),
  // oriented from the lower id.
  std::vector<io::SnapshotContact> cs;
  for (const ContactSample& c : samples_) {
    if (!store_.owned(c.lo)) continue;
    const bool flip = store_.gid[c.lo] > store_.gid[c.hi];
    io::SnapshotContact k;
    k.a = flip ? store_.gid[c.hi] : store_.gid[c.lo];
    k.b = flip ? store_.gid[c.lo] : store_.gid[c.hi];
    k.fn = c.fn;
    k.sliding = c.sliding;
    for (int a = 0; a < 3; ++a) {
      k.branch[a] = flip ? -c.d[a] : c.d[a];
      k.ft[a] = flip ? -c.ft[a] : c.ft[a];
    }
    cs.push_back(k);
  }
  io::SnapshotInfo info;
  info.step = step_;
  info.time = time_;
  info.tau = snapshot_tau_;
  info.mu = law_.mu;
  info.kn = law_.kn;
  info.kt = law_.kt;
  info.box = box_.lengths();
  info.particles = total_particles_;
  io::write_snapshot(comm_, output_dir(), info, rows, cs);
}

}  // namespace pardem
