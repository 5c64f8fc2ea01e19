// What a run reports: the start-up description (also --check), progress lines, the final summary.
#include <sys/resource.h>

#include <algorithm>
#include <cmath>

#include "pardem/core/log.hpp"
#include "pardem/core/memory.hpp"
#include "pardem/minimize/petsc_session.hpp"
#include "pardem/run/phase_kind.hpp"
#include "pardem/run/simulation.hpp"

namespace pardem {

namespace {

std::string hms(double s) {
  if (!std::isfinite(s) || s < 0) return "--:--:--";
  const long t = static_cast<long>(s + 0.5);
  return format("%02ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
}

// The structures' bytes at the end of the run, summed over ranks, per particle: where the resident
// set goes (docs/performance.md "Memory"; the resident set is a peak, this is the state at the end).
std::string memory_account(const Engine& engine, const Comm& comm, std::int64_t particles) {
  const auto parts = engine.memory();
  std::vector<std::int64_t> bytes;
  for (const auto& p : parts) bytes.push_back(p.second);
  comm.sum_inplace(bytes);
  std::int64_t total = 0;
  std::string line;
  for (size_t k = 0; k < parts.size(); ++k) {
    total += bytes[k];
    line += format("%s %s %.0f", k ? "," : "", parts[k].first, double(bytes[k]) / double(particles));
  }
  return format("memory by structure at the end, bytes per particle (all ranks): %.0f =", double(total) / particles) +
         line;
}

}  // namespace

std::vector<std::string> Simulation::describe() const {
  std::vector<std::string> out;
  const Derived& d = derived_;
  out.push_back(format("pardem-mpi %s: job %s ('%s') on %d rank(s), decomposition %s", PARDEM_VERSION,
                       job_.file.c_str(), job_.name.c_str(), comm_.size(),
                       engine_->decomposition().describe().c_str()));
  out.push_back(
      format("particles: N = %lld, radii [%.4g, %.4g] mean %.4g, density %.6g, "
             "box %.5g x %.5g x %.5g, volume fraction %.4f",
             static_cast<long long>(totals_.count), d.r_min, d.r_max, d.r_mean, job_.particles.density,
             engine_->box().length(0), engine_->box().length(1), engine_->box().length(2),
             totals_.volume / engine_->box().volume()));
  const contact::LawParams& law = engine_->config().law;
  const BackgroundDamping& damping = engine_->config().damping;
  if (law.model == contact::Model::HertzMindlin) {
    const contact::HertzMaterial& m = law.hertz;
    out.push_back(
        format("contact: Hertz-Mindlin, E %.6g, nu %.6g (E* %.6g, G* %.6g), restitution %.6g (beta %.6g), mu %.6g; "
               "background damping %.6g (translation), %.6g (rotation)",
               m.youngs, m.poisson, m.e_star(), m.g_star(), m.restitution, m.beta(), law.mu, damping.translational,
               damping.rotational));
    out.push_back(format("tc and omega0 at the impact speed %.6g (contact.impact_speed): the smallest pair's largest "
                         "overlap %.4g r_min; tc = 2.8683 (m*^2 / (R* E*^2 v))^(1/5), omega0 = sqrt(S_n(delta_max) / m*)",
                         job_.contact.impact_speed, d.largest_overlap));
  } else {
    out.push_back(
        format("contact: kn %.6g, kt %.6g, gamma_n %.6g, gamma_t %.6g, mu %.6g; "
               "background damping %.6g (translation), %.6g (rotation)",
               law.kn, law.kt, law.gamma_n, law.gamma_t, law.mu, damping.translational, damping.rotational));
  }
  if (law.rolling.on()) {
    const contact::RollingParams& r = law.rolling;
    out.push_back(format("rolling resistance: k_r %.6g, gamma_r %.6g, mu_r %.6g; torsion: k_o %.6g, gamma_o %.6g, "
                         "mu_o %.6g (Luding 2008, couples at R*)",
                         r.kr, r.gamma_r, r.mu_r, r.ko, r.gamma_o, r.mu_o));
  }
  out.push_back("pair (radii)            tc          e_n       eta/omega0");
  auto row = [&](const char* name, double r, const contact::PairTiming& t) {
    out.push_back(format("%-8s (%5.3g, %5.3g)   %.5g   %.6f   %.4g", name, r, r, t.tc, t.e_n, t.eta / t.omega0));
  };
  row("smallest", d.r_min, d.smallest);
  row("mean", d.r_mean, d.mean);
  row("largest", d.r_max, d.largest);
  out.push_back(format("dt = %.6g = tc_min / %.4g; stability bound dt <= %.4g (tc_min / %.3g)", d.dt, d.tc_min / d.dt,
                       d.dt_bound, d.tc_min / d.dt_bound));
  out.push_back(format("kernel: friction %s, contact damping %s; neighbor skin %.4g",
                       d.kernel.friction ? "on" : "off (mu = 0)", d.kernel.damping ? "on" : "off",
                       job_.neighbors.skin));
  if (std::any_of(plan_.begin(), plan_.end(), [](const PhasePlan& p) {
        return p.kind->minimizes() && p.spec.text("solver") != "fire";
      })) {
    std::string env;
    for (const auto& name : minimize::ignored_petsc_environment()) env += (env.empty() ? "" : ", ") + name;
    out.push_back(
        "PETSc: the options of petsc_options only (~/.petscrc, ./.petscrc, ./petscrc, PETSC_OPTIONS and "
        "PETSC_OPTIONS_YAML are not read)" +
        (env.empty() ? std::string() : "; " + env + " set in the environment: ignored"));
  }
  std::int64_t total = 0;
  bool servo_before = false;  // the boxes from here on are where a stress servo will leave them
  for (const auto& p : plan_) {
    total += p.steps;
    const std::string extra = p.kind->describe(p);
    const std::string end = p.box_end_known ? format("%.5g x %.5g x %.5g", p.box_end[0], p.box_end[1], p.box_end[2])
                                            : std::string("(the servo's)");
    const std::string begin = servo_before ? std::string("(after the servo)")
                                           : format("%.5g x %.5g x %.5g", p.box_begin[0], p.box_begin[1], p.box_begin[2]);
    out.push_back(format("phase %-10s %-9s %9lld steps (t = %.6g), box %s -> %s%s", p.spec.name.c_str(),
                         p.spec.kind.c_str(), static_cast<long long>(p.steps), p.steps * d.dt, begin.c_str(),
                         servo_before && p.box_end_known ? "(planned when it begins)" : end.c_str(), extra.c_str()));
    servo_before = servo_before || !p.box_end_known;
  }
  out.push_back(format("total: %lld steps (at most; relax and isotropic-to-pressure phases may end early), %.4g "
                       "particle-steps",
                       static_cast<long long>(total), static_cast<double>(total) * totals_.count));
  return out;
}

void Simulation::start_report() const {
  for (const auto& line : describe()) log_info(line);
  if (progress_.resume.from_checkpoint)
    log_info(format(
        "%s %s: %lld particles, %s, read in %.3f s", progress_.resume.resuming ? "restart from" : "start from",
        progress_.resume.resuming ? opt_.restart.c_str() : job_.particles.start_from.c_str(),
        static_cast<long long>(totals_.count),
        progress_.resume.resuming
            ? format("phase %zu '%s' step %lld", progress_.resume.phase,
                     progress_.resume.phase < plan_.size() ? plan_[progress_.resume.phase].spec.name.c_str() : "(done)",
                     static_cast<long long>(progress_.resume.step))
                  .c_str()
            : "the job's first phase",
        last_read_.seconds));
}

void Simulation::progress(size_t phase, std::int64_t k, std::int64_t steps, double tau, bool force) {
  if (opt_.quiet || !comm_.root() || job_.output.progress_seconds <= 0) return;
  const double now = wall_seconds();
  if (!force && now - wall_last_progress_ < job_.output.progress_seconds) return;
  const double rate = (engine_->step_count() - progress_step_) / std::max(now - wall_last_progress_, 1e-9);
  wall_last_progress_ = now;
  progress_step_ = engine_->step_count();
  const std::string tau_text = std::isnan(tau) ? std::string("   -  ") : format("%.4f", tau);
  log_info(
      format("[%s] step %lld/%lld t = %.6g tau = %s | %.0f steps/s, %.3g particle-steps/s | "
             "ETA phase %s, run %s",
             plan_[phase].spec.name.c_str(), static_cast<long long>(k), static_cast<long long>(steps), engine_->time(),
             tau_text.c_str(), rate, rate * totals_.count, hms((steps - k) / rate).c_str(),
             hms((total_steps_planned_ - progress_.steps_done) / rate).c_str()));
}

void Simulation::final_report() {
  const double wall = wall_seconds() - wall_start_;
  std::vector<double> mx, mine;
  for (int s = 0; s < static_cast<int>(Section::Count); ++s)
    mine.push_back(engine_->timers().get(static_cast<Section>(s)));
  mx = mine;
  comm_.max_inplace(mx);
  const std::int64_t ghosts = comm_.sum(static_cast<std::int64_t>(engine_->store().n_ghost()));
  const std::int64_t pairs = comm_.sum(engine_->pairs_evaluated()), touching = comm_.sum(engine_->pairs_touching());
  // Halo and memory per rank (min / mean / max), for docs/performance.md's scaling model.
  const std::int64_t g = engine_->store().n_ghost();
  const std::int64_t gmin = -comm_.max(-g), gmax = comm_.max(g);
  const std::int64_t nbr = comm_.max(static_cast<std::int64_t>(engine_->decomposition().neighbor_ranks().size()));
  const double fwd =
      static_cast<double>(engine_->halo().stats().bytes_forward) / std::max<double>(1.0, double(engine_->step_count()));
  const double fwd_max = comm_.max(fwd);
  struct rusage ru {};
  getrusage(RUSAGE_SELF, &ru);
  const std::int64_t rss = std::max<std::int64_t>(static_cast<std::int64_t>(ru.ru_maxrss) * 1024,  // Linux: kB
                                                  memory_traced_peak_bytes());
  const std::int64_t rss_max = comm_.max(rss), rss_sum = comm_.sum(rss);
  const std::int64_t moved = engine_->particles_moved();
  const std::string structures = memory_account(*engine_, comm_, totals_.count);  // (collective)
  if (opt_.quiet) return;
  // Counted, not timed: the force loop waits for the rank with the longest pair list.
  log_info(
      format("balance: force-loop work (pair-list entries) max/mean over ranks %.4f over the run, %.4f at the "
             "last rebuild, %.4f at worst; %lld rebalances (%.3f s, %lld particles moved), decomposition %s",
             engine_->work_imbalance(), engine_->work_imbalance_now(), engine_->work_imbalance_worst(),
             static_cast<long long>(engine_->rebalances()), engine_->rebalance_seconds(), static_cast<long long>(moved),
             engine_->decomposition().describe().c_str()));
  log_info(
      format("halo: ghosts per rank %lld / %.0f / %lld (min / mean / max), up to %lld neighbor ranks, "
             "%.0f bytes sent per step by the busiest rank",
             static_cast<long long>(gmin), double(ghosts) / comm_.size(), static_cast<long long>(gmax),
             static_cast<long long>(nbr), fwd_max));
  log_info(format("memory: max resident %.1f MB per rank (largest), %.1f MB in all, %.0f bytes per particle",
                  rss_max / 1e6, rss_sum / 1e6, double(rss_sum) / totals_.count));
  log_info(structures);
  const std::int64_t steps = progress_.steps_done - steps_at_start_;  // by this process (a restart continues)
  log_info(
      format("done: %lld steps in %.3f s wall, %.4g particle-steps/s (%.4g per rank), "
             "%lld rebuilds, %lld ghosts, max inertial number in deform phases %.3g",
             static_cast<long long>(steps), wall, steps * double(totals_.count) / wall,
             steps * double(totals_.count) / wall / comm_.size(), static_cast<long long>(engine_->rebuilds()),
             static_cast<long long>(ghosts), progress_.test.max_inertial));
  log_info(
      format("pair list: %.3g entries per particle per step, %.1f %% of them touching "
             "(skin %.4g)",
             double(pairs) / std::max<double>(1.0, double(steps + 1)) / totals_.count,
             100.0 * touching / std::max<double>(1.0, double(pairs)), job_.neighbors.skin));
  std::string line = "time (s, rank 0 / max over ranks):";
  for (int s = 0; s < static_cast<int>(Section::Count); ++s)
    line += format(" %s %.3f/%.3f", section_name(static_cast<Section>(s)), mine[s], mx[s]);
  log_info(line);
  if (const auto* series = outputs_->series())
    log_info("time series: " + series->path() + format(" (%lld rows)", static_cast<long long>(series->rows())));
}

}  // namespace pardem
