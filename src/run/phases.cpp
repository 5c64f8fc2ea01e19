// Running the phases of a job: box paths, output cadence, relaxation criteria, progress lines,
// and the time-series columns (declared once, here, for the writer and the row builder alike).
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>

#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/io/particle_file.hpp"
#include "signals.hpp"
#include "pardem/run/simulation.hpp"

namespace pardem {

namespace {

struct RowData {
  std::int64_t step;
  double t, tau;
  int phase;
  Vec3 L, L0, rate;
  const GlobalQuantities* g;
};

using Emit = std::function<void(const RowData&, std::vector<double>&)>;

void put(std::vector<double>& o, const Vec3& v) { o.insert(o.end(), {v[0], v[1], v[2]}); }
void put(std::vector<double>& o, const Mat3& m) {
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) o.push_back(m(a, b));
}

// Every time-series column: name, width, integer?, description, and how to fill it.
const std::vector<std::pair<io::Column, Emit>>& row_spec() {
  using C = io::Column;
  static const std::vector<std::pair<io::Column, Emit>> spec = {
      {C{"step", 1, true, "time step number"}, [](auto& r, auto& o) { o.push_back(double(r.step)); }},
      {C{"t", 1, false, "time"}, [](auto& r, auto& o) { o.push_back(r.t); }},
      {C{"phase", 1, true, "index of the phase in the job"}, [](auto& r, auto& o) { o.push_back(r.phase); }},
      {C{"tau", 1, false, "t / period in deform phases, NaN elsewhere"}, [](auto& r, auto& o) { o.push_back(r.tau); }},
      {C{"box", 3, false, "box lengths Lx, Ly, Lz"}, [](auto& r, auto& o) { put(o, r.L); }},
      {C{"strain", 3, false, "engineering strain 1 - L/L0 per axis (compression positive)"},
       [](auto& r, auto& o) { put(o, engineering_strain(r.L, r.L0)); }},
      {C{"strain_true", 3, false, "true strain ln(L0/L) per axis"},
       [](auto& r, auto& o) { put(o, true_strain(r.L, r.L0)); }},
      {C{"strain_dev", 1, false, "deviatoric engineering strain sqrt(sum (e_i-e_j)^2 / 2)"},
       [](auto& r, auto& o) { o.push_back(deviatoric_strain(engineering_strain(r.L, r.L0))); }},
      {C{"strain_dev_true", 1, false, "deviatoric true strain"},
       [](auto& r, auto& o) { o.push_back(deviatoric_strain(true_strain(r.L, r.L0))); }},
      {C{"strain_rate", 3, false, "strain rate per axis, -dL/dt / L"}, [](auto& r, auto& o) { put(o, r.rate); }},
      {C{"volume_fraction", 1, false, "solid volume / box volume"}, [](auto& r, auto& o) { o.push_back(r.g->volume_fraction); }},
      {C{"stress", 9, false, "stress tensor (contact + kinetic), compression positive"},
       [](auto& r, auto& o) { put(o, r.g->stress); }},
      {C{"stress_kinetic", 9, false, "kinetic part sum m v v / V"}, [](auto& r, auto& o) { put(o, r.g->stress_kinetic); }},
      {C{"pressure", 1, false, "p = tr(sigma)/3"}, [](auto& r, auto& o) { o.push_back(r.g->pressure); }},
      {C{"stress_dev", 1, false, "sigma_dev = sqrt(3 J2)"}, [](auto& r, auto& o) { o.push_back(r.g->stress_dev); }},
      {C{"s_dev", 1, false, "S_dev = sigma_dev / p"}, [](auto& r, auto& o) { o.push_back(r.g->s_dev); }},
      {C{"s_dev_signed", 1, false, "S_dev with the sign of sigma_zz - (sigma_xx + sigma_yy)/2"},
       [](auto& r, auto& o) { o.push_back(r.g->s_dev_signed); }},
      {C{"fabric", 9, false, "fabric tensor (1/V) sum_p V_p sum_c n n"}, [](auto& r, auto& o) { put(o, r.g->fabric); }},
      {C{"f_dev", 1, false, "F_dev = sqrt(3 J2) of the fabric"}, [](auto& r, auto& o) { o.push_back(r.g->f_dev); }},
      {C{"f_dev_signed", 1, false, "F_dev with the sign of F_zz - (F_xx + F_yy)/2"},
       [](auto& r, auto& o) { o.push_back(r.g->f_dev_signed); }},
      {C{"contacts", 1, true, "number of contacts"}, [](auto& r, auto& o) { o.push_back(double(r.g->contacts)); }},
      {C{"rattlers", 1, true, "particles with fewer than 4 (mu = 0) or 2 (mu > 0) contacts"},
       [](auto& r, auto& o) { o.push_back(double(r.g->rattlers)); }},
      {C{"coordination", 1, false, "C = 2 contacts / particles"}, [](auto& r, auto& o) { o.push_back(r.g->coordination); }},
      {C{"coordination_nonrattler", 1, false, "mean contacts of the non-rattlers"},
       [](auto& r, auto& o) { o.push_back(r.g->coordination_nonrattler); }},
      {C{"e_kin", 1, false, "translational kinetic energy"}, [](auto& r, auto& o) { o.push_back(r.g->e_kin); }},
      {C{"e_kin_rot", 1, false, "rotational kinetic energy"}, [](auto& r, auto& o) { o.push_back(r.g->e_kin_rot); }},
      {C{"e_elastic", 1, false, "elastic energy, normal springs"}, [](auto& r, auto& o) { o.push_back(r.g->e_el_normal); }},
      {C{"e_elastic_t", 1, false, "elastic energy, tangential springs"}, [](auto& r, auto& o) { o.push_back(r.g->e_el_tangential); }},
      {C{"mean_fn", 1, false, "mean normal contact force"}, [](auto& r, auto& o) { o.push_back(r.g->mean_fn); }},
      {C{"unbalanced_force", 1, false, "<|sum of contact forces on p|> / <f_n>"},
       [](auto& r, auto& o) { o.push_back(r.g->mean_unbalanced); }},
      {C{"inertial_number", 1, false, "max rate * <d> * sqrt(rho / p)"}, [](auto& r, auto& o) { o.push_back(r.g->inertial_number); }},
      {C{"phi_wsl", 1, false, "fraction of contacts weak (f_n < <f_n>) and sliding"}, [](auto& r, auto& o) { o.push_back(r.g->frac_wsl); }},
      {C{"phi_ssl", 1, false, "fraction strong and sliding"}, [](auto& r, auto& o) { o.push_back(r.g->frac_ssl); }},
      {C{"phi_wst", 1, false, "fraction weak and sticking"}, [](auto& r, auto& o) { o.push_back(r.g->frac_wst); }},
      {C{"phi_sst", 1, false, "fraction strong and sticking"}, [](auto& r, auto& o) { o.push_back(r.g->frac_sst); }},
      {C{"max_overlap", 1, false, "largest overlap / smaller radius"}, [](auto& r, auto& o) { o.push_back(r.g->max_overlap_ratio); }},
  };
  return spec;
}

std::string hms(double s) {
  if (!std::isfinite(s) || s < 0) return "--:--:--";
  const long t = static_cast<long>(s + 0.5);
  return format("%02ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
}

}  // namespace

std::vector<io::Column> Simulation::columns() const {
  std::vector<io::Column> c;
  for (const auto& [col, emit] : row_spec()) c.push_back(col);
  return c;
}

void Simulation::write_row(size_t phase, double tau, const Vec3& rate, const GlobalQuantities& g) {
  if (!series_) return;
  ScopedTimer t(timers_, Section::IO);
  RowData r{step_, time_, tau, static_cast<int>(phase), box_.lengths(), strain_reference_, rate, &g};
  std::vector<double> values;
  for (const auto& [col, emit] : row_spec()) emit(r, values);
  series_->append(values);
}

void Simulation::write_polar(size_t phase, double tau, const PolarDistribution& p) {
  last_polar_tau_ = tau;  // on every rank: it decides whether the next (collective) measurement runs
  if (!series_) return;
  ScopedTimer t(timers_, Section::IO);
  auto vec = [](const auto& a) { return std::vector<double>(a.begin(), a.end()); };
  series_->write_polar(polar_index_++,
                       {{"tau", tau}, {"t", time_}, {"step", double(step_)}, {"phase", double(phase)}},
                       {{"theta", vec(p.theta)}, {"count", vec(p.count)}, {"density", vec(p.density)},
                        {"mean_fn", vec(p.mean_fn)}, {"mean_mobilization", vec(p.mean_mobilization)}});
}

void Simulation::open_time_series() {
  if (!opt_.write_files || !job_.output.timeseries) return;
  const std::string path = output_dir() + "/timeseries.h5";
  if (comm_.root()) {
    // A restart continues the file it left (rows after its step are dropped); otherwise a new one.
    series_ = std::make_unique<io::TimeSeriesWriter>(path, columns(), resuming_, step_);
    if (!resuming_ || series_->rows() == 0) {
      series_->write_attribute("job_text", job_.text);
      series_->write_attribute("job_overrides", overrides_text());
      series_->write_attribute("job_file", job_.file);
      series_->write_attribute("version", PARDEM_VERSION);
      series_->write_attribute("dt", derived_.dt);
      series_->write_attribute("tc_min", derived_.tc_min);
      series_->write_attribute("ranks", double(comm_.size()));
    }
    polar_index_ = series_->polar_groups();
  }
  MPI_Bcast(&polar_index_, 1, MPI_INT, 0, comm_.raw());
  // A restart at a phase start whose polar distribution the interrupted run had already written
  // (after the checkpoint, at the same step) does not write it twice.
  double polar_here[2] = {-1, 0};
  if (comm_.root() && resuming_) {
    polar_here[0] = series_->last_polar_step();
    polar_here[1] = series_->last_polar_tau();
  }
  MPI_Bcast(polar_here, 2, MPI_DOUBLE, 0, comm_.raw());
  if (polar_here[0] == static_cast<double>(step_)) last_polar_tau_ = polar_here[1];
}

void Simulation::run() {
  const std::string dir = output_dir();
  if (opt_.write_files && comm_.root()) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw Error("cannot create output directory " + dir + ": " + ec.message());
  }
  open_time_series();
  if (job_.checkpoint.on_signal) install_stop_signals();
  total_steps_planned_ = 0;
  for (size_t k = resume_phase_; k < plan_.size(); ++k) total_steps_planned_ += plan_[k].steps;
  total_steps_planned_ += steps_done_ - (resuming_ ? resume_step_ : 0);
  if (!opt_.quiet) {
    for (const auto& line : describe()) log_info(line);
    if (from_checkpoint_)
      log_info(format("%s %s: %lld particles, %s, read in %.3f s", resuming_ ? "restart from" : "start from",
                      resuming_ ? opt_.restart.c_str() : job_.particles.start_from.c_str(),
                      static_cast<long long>(total_particles_),
                      resuming_ ? format("phase %zu '%s' step %lld", resume_phase_,
                                         resume_phase_ < plan_.size() ? plan_[resume_phase_].spec.name.c_str() : "(done)",
                                         static_cast<long long>(resume_step_)).c_str()
                                : "the job's first phase",
                      last_read_.seconds));
  }
  wall_start_ = wall_last_progress_ = wall_last_checkpoint_ = wall_seconds();
  progress_step_ = step_;
  steps_at_start_ = steps_done_;
  if (!resuming_) {  // a restart continues a time series that already has this row
    ScopedTimer t(timers_, Section::Analysis);
    if (from_checkpoint_) measure_without_advancing();
    const GlobalQuantities g = measure();
    write_row(0, NAN, Vec3::Zero(), g);
  }
  for (size_t k = resume_phase_; k < plan_.size(); ++k) run_phase(k, k == resume_phase_ ? resume_step_ : 0);
  final_report();
}

void Simulation::run_phase(size_t index, std::int64_t first_step) {
  const PhasePlan& p = plan_[index];
  const io::PhaseSpec& ps = p.spec;
  const bool deform = ps.kind == io::PhaseKind::Deform;
  const long every = ps.output_every > 0 ? ps.output_every : job_.output.every;
  if (first_step == 0) phase_box_ = box_.lengths();
  const Vec3 L0 = phase_box_;
  CosineCycle cycle = p.cycle;
  if (deform) {
    if (ps.tau_begin == 0.0 && first_step == 0) {  // the element test starts here
      strain_reference_ = L0;
      has_reference_ = true;
    }
    cycle.L0 = strain_reference_;
  }
  const double dt = derived_.dt;
  auto tau_at = [&](std::int64_t kk) { return std::min(ps.tau_begin + static_cast<double>(kk) * dt / ps.period, ps.tau_end); };
  std::vector<double> polar;  // requested tau values this phase has still to reach, ascending
  if (deform)
    for (double tau : job_.output.polar_tau)
      if (tau >= ps.tau_begin && tau <= ps.tau_end && (first_step == 0 || tau > tau_at(first_step))) polar.push_back(tau);
  std::sort(polar.begin(), polar.end());
  size_t next_polar = 0;
  if (next_polar < polar.size() && polar[next_polar] == ps.tau_begin) {  // the state right now,
    if (last_polar_tau_ != ps.tau_begin) {  // unless the previous phase ended there and wrote it
      ScopedTimer t(timers_, Section::Analysis);
      if (!samples_current_) measure_without_advancing();  // (freed after the last output step, or none yet after a restart)
      write_polar(index, ps.tau_begin, measure_polar());
    }
    ++next_polar;
  }
  bool criteria_met = false;
  std::int64_t k = first_step;
  for (; k < p.steps; ++k) {
    const std::int64_t kk = k + 1;
    const double t = static_cast<double>(kk) * dt;
    Vec3 L = L0;
    double tau = NAN;
    switch (ps.kind) {
      case io::PhaseKind::Gas:
      case io::PhaseKind::Relax:
        strain_rate_ = Vec3::Zero();
        break;
      case io::PhaseKind::Isotropic:
        L = half_cosine_lengths(L0, p.box_end, t, ps.duration);
        strain_rate_ = half_cosine_rate(L0, p.box_end, t, ps.duration);
        break;
      case io::PhaseKind::Deform:
        tau = tau_at(kk);
        L = cycle.lengths(tau);
        strain_rate_ = cycle.strain_rate(tau);
        break;
    }
    const bool row = kk % every == 0 || kk == p.steps;
    const bool polar_due = next_polar < polar.size() && tau >= polar[next_polar];
    // Counted per phase, like the rows: with snapshot_every a multiple of the row cadence every
    // snapshot has its time-series row (tools/pardem-recompute compares them).
    const bool snapshot = job_.output.snapshot_every > 0 && kk % job_.output.snapshot_every == 0;
    current_phase_ = index;
    current_phase_step_ = k;  // (if this step blows up, the emergency checkpoint is of its start)
    step(L, row || polar_due || snapshot);
    ++steps_done_;
    if (row || polar_due) {
      ScopedTimer timer(timers_, Section::Analysis);
      if (row) {
        const GlobalQuantities g = measure();
        write_row(index, tau, strain_rate_, g);
        if (deform) max_inertial_ = std::max(max_inertial_, g.inertial_number);
        if (ps.kind == io::PhaseKind::Relax && (ps.kinetic_ratio > 0 || ps.unbalanced_force > 0)) {
          const double ratio = (g.e_kin + g.e_kin_rot) / g.e_el_normal;
          criteria_met = (ps.kinetic_ratio == 0 || ratio < ps.kinetic_ratio) &&
                         (ps.unbalanced_force == 0 || g.mean_unbalanced < ps.unbalanced_force);
          if (criteria_met && !opt_.quiet)
            log_info(format("phase %s: relaxed at t = %.6g: E_kin/E_el = %.3g, unbalanced force %.3g",
                            ps.name.c_str(), time_, ratio, g.mean_unbalanced));
        }
      }
      while (next_polar < polar.size() && tau >= polar[next_polar]) {
        write_polar(index, polar[next_polar], measure_polar());
        ++next_polar;
      }
    }
    if (snapshot) {
      snapshot_tau_ = tau;
      write_snapshot();
    }
    // This step's contact samples have been used: freed, they do not add to the peak memory of
    // a checkpoint that follows (~450 bytes per particle).
    if (row || polar_due || snapshot) {
      std::vector<ContactSample>().swap(samples_);
      samples_current_ = false;
    }
    progress(index, kk, p.steps, tau, false);
    if (criteria_met) break;
    const bool periodic = (job_.checkpoint.every_steps > 0 && step_ % job_.checkpoint.every_steps == 0) ||
                          wall_checkpoint_due_;
    if (kk < p.steps && (periodic || stop_requested_))
      periodic_checkpoint(index, kk, stop_requested_ ? "signal" : "periodic");
    if (stop_requested_ && kk < p.steps) break;
  }
  const bool finished = criteria_met || k >= p.steps;
  if (ps.kind == io::PhaseKind::Relax && (ps.kinetic_ratio > 0 || ps.unbalanced_force > 0) &&
      !criteria_met && finished && !opt_.quiet)
    log_info(format("phase %s: reached its duration before the relaxation criteria", ps.name.c_str()));
  strain_rate_ = Vec3::Zero();
  if (!finished) throw_interrupted();  // a signal arrived: the checkpoint is written
  // Steps a relax phase did not need no longer count towards the ETA.
  total_steps_planned_ -= p.steps - std::min<std::int64_t>(k + 1, p.steps);
  progress(index, std::min<std::int64_t>(k + 1, p.steps), p.steps, NAN, true);
  if (opt_.write_files && job_.output.particle_files) {
    ScopedTimer t(timers_, Section::IO);
    write_particles(output_dir() + "/particles-" + ps.name + ".csv");
  }
  if (opt_.write_files && job_.checkpoint.at_phase_end) {
    const std::string path = output_dir() + "/checkpoint-" + ps.name + ".h5";
    write_checkpoint(path, index + 1, 0);
    if (!opt_.quiet)
      log_info(format("checkpoint %s (%.1f MB, %.3f s)", path.c_str(), last_write_.bytes / 1e6, last_write_.seconds));
  } else if (job_.checkpoint.every_steps > 0 && step_ % job_.checkpoint.every_steps == 0) {
    periodic_checkpoint(index + 1, 0, "periodic");
  } else if (stop_requested_ || wall_checkpoint_due_) {
    periodic_checkpoint(index + 1, 0, stop_requested_ ? "signal" : "periodic");
  }
  if (stop_requested_) throw_interrupted();
}

std::string Simulation::output_dir() const {
  return opt_.output_dir.empty() ? job_.output_dir : opt_.output_dir;
}

void Simulation::write_particles(const std::string& path) const {
  const auto all = gather_state();  // every rank: simple, and only at phase ends
  if (!comm_.root()) return;
  io::ParticleSet set;
  set.box = box_.lengths();
  set.particles.resize(all.size());
  for (size_t k = 0; k < all.size(); ++k) {
    auto& r = set.particles[k];
    r.id = all[k].id;
    r.radius = all[k].radius;
    r.x = box_.position(all[k].pos);
    r.v = all[k].v;
    r.w = all[k].w;
  }
  io::write_particle_csv(path, set);
}

void Simulation::progress(size_t phase, std::int64_t k, std::int64_t steps, double tau, bool force) {
  if (opt_.quiet || !comm_.root() || job_.output.progress_seconds <= 0) return;
  const double now = wall_seconds();
  if (!force && now - wall_last_progress_ < job_.output.progress_seconds) return;
  const double rate = (step_ - progress_step_) / std::max(now - wall_last_progress_, 1e-9);
  wall_last_progress_ = now;
  progress_step_ = step_;
  const std::string tau_text = std::isnan(tau) ? std::string("   -  ") : format("%.4f", tau);
  log_info(format("[%s] step %lld/%lld t = %.6g tau = %s | %.0f steps/s, %.3g particle-steps/s | "
                  "ETA phase %s, run %s",
                  plan_[phase].spec.name.c_str(), static_cast<long long>(k),
                  static_cast<long long>(steps), time_, tau_text.c_str(), rate, rate * total_particles_,
                  hms((steps - k) / rate).c_str(), hms((total_steps_planned_ - steps_done_) / rate).c_str()));
}

void Simulation::final_report() {
  const double wall = wall_seconds() - wall_start_;
  std::vector<double> mx, mine;
  for (int s = 0; s < static_cast<int>(Section::Count); ++s) mine.push_back(timers_.get(static_cast<Section>(s)));
  mx = mine;
  comm_.max_inplace(mx);
  const std::int64_t ghosts = comm_.sum(static_cast<std::int64_t>(store_.n_ghost()));
  const std::int64_t pairs = comm_.sum(pairs_evaluated_), touching = comm_.sum(pairs_touching_);
  // Halo and memory per rank (min / mean / max), for docs/performance.md's scaling model.
  const std::int64_t g = store_.n_ghost();
  const std::int64_t gmin = -comm_.max(-g), gmax = comm_.max(g);
  const std::int64_t nbr = comm_.max(static_cast<std::int64_t>(dec_->neighbor_ranks().size()));
  const double fwd = static_cast<double>(halo_->stats().bytes_forward) / std::max<double>(1.0, double(step_));
  const double fwd_max = comm_.max(fwd);
  struct rusage ru {};
  getrusage(RUSAGE_SELF, &ru);
  const std::int64_t rss = static_cast<std::int64_t>(ru.ru_maxrss) * 1024;  // Linux: kB
  const std::int64_t rss_max = comm_.max(rss), rss_sum = comm_.sum(rss);
  if (opt_.quiet) return;
  log_info(format("halo: ghosts per rank %lld / %.0f / %lld (min / mean / max), up to %lld neighbor ranks, "
                  "%.0f bytes sent per step by the busiest rank", static_cast<long long>(gmin),
                  double(ghosts) / comm_.size(), static_cast<long long>(gmax), static_cast<long long>(nbr), fwd_max));
  log_info(format("memory: max resident %.1f MB per rank (largest), %.1f MB in all, %.0f bytes per particle",
                  rss_max / 1e6, rss_sum / 1e6, double(rss_sum) / total_particles_));
  const std::int64_t steps = steps_done_ - steps_at_start_;  // by this process (a restart continues)
  log_info(format("done: %lld steps in %.3f s wall, %.4g particle-steps/s (%.4g per rank), "
                  "%lld rebuilds, %lld ghosts, max inertial number in deform phases %.3g",
                  static_cast<long long>(steps), wall, steps * double(total_particles_) / wall,
                  steps * double(total_particles_) / wall / comm_.size(),
                  static_cast<long long>(rebuilds_), static_cast<long long>(ghosts), max_inertial_));
  log_info(format("pair list: %.3g entries per particle per step, %.1f %% of them touching "
                  "(skin %.4g)", double(pairs) / std::max<double>(1.0, double(steps + 1)) / total_particles_,
                  100.0 * touching / std::max<double>(1.0, double(pairs)), job_.neighbors.skin));
  std::string line = "time (s, rank 0 / max over ranks):";
  for (int s = 0; s < static_cast<int>(Section::Count); ++s)
    line += format(" %s %.3f/%.3f", section_name(static_cast<Section>(s)), mine[s], mx[s]);
  log_info(line);
  if (series_) log_info("time series: " + series_->path() + format(" (%lld rows)", static_cast<long long>(series_->rows())));
}

}  // namespace pardem
