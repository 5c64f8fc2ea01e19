// Start-up: the initial particles (random gas or a file), the derived physics and its checks,
// the phase plan and the decomposition, and the report printed before running.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/core/random.hpp"
#include "pardem/io/particle_file.hpp"
#include "pardem/run/simulation.hpp"

namespace pardem {

namespace {
constexpr double kPi = 3.14159265358979323846;

double sphere_volume(double a) { return 4.0 / 3.0 * kPi * a * a * a; }

}  // namespace

// ---------------------------------------------------------------------------------------------
void Simulation::setup_decomposition() {
  // Decomposition: the smallest box of the whole job decides.
  Vec3 Lmin = box_.lengths();
  for (const auto& p : plan_) Lmin = Lmin.cwiseMin(p.box_min);
  const double rc = 2.0 * derived_.r_max + job_.neighbors.skin;
  for (int a = 0; a < 3; ++a) {
    if (Lmin[a] < 3.0 * rc) {
      throw JobError(format("%s: the box becomes %.5g long along %c, less than three neighbor "
                            "cutoffs (3 x (2 r_max + skin) = %.5g): use more particles or a "
                            "smaller deformation", job_.file.c_str(), Lmin[a], "xyz"[a], 3.0 * rc));
    }
  }
  std::array<int, 3> dims = job_.decomposition.grid;
  if (dims[0] == 0) {
    dims = CartesianDecomposition::choose_dims(comm_.size(), Lmin, rc);
  } else if (dims[0] * dims[1] * dims[2] != comm_.size()) {
    throw JobError(format("%s: decomposition.grid %d x %d x %d needs %d ranks, running on %d",
                          job_.locate("decomposition.grid").c_str(), dims[0], dims[1], dims[2],
                          dims[0] * dims[1] * dims[2], comm_.size()));
  } else {
    for (int a = 0; a < 3; ++a)
      if (dims[a] > 1 && Lmin[a] / dims[a] < rc)
        throw JobError(format("%s: %d ranks along %c make regions %.4g wide when the box is "
                              "smallest, narrower than the ghost layer %.4g",
                              job_.locate("decomposition.grid").c_str(), dims[a], "xyz"[a],
                              Lmin[a] / dims[a], rc));
  }
  dec_ = std::make_unique<CartesianDecomposition>(comm_.rank(), dims);
  halo_ = std::make_unique<Halo>(comm_, *dec_);

}

// ---------------------------------------------------------------------------------------------
void Simulation::check_physics() {
  const auto& c = job_.contact;
  law_ = {c.kn, c.kt, c.gamma_n, c.gamma_t, c.mu};
  damping_ = {job_.damping.translational, job_.damping.rotational};
  const double rho = job_.particles.density;
  auto mass = [&](double r) { return rho * sphere_volume(r); };
  Derived& d = derived_;
  d.m_min = mass(d.r_min);
  d.smallest = contact::normal_timing(law_, d.m_min, d.m_min);
  d.mean = contact::normal_timing(law_, mass(d.r_mean), mass(d.r_mean));
  d.largest = contact::normal_timing(law_, mass(d.r_max), mass(d.r_max));
  d.tangential_smallest = contact::tangential_timing(law_, d.m_min, d.m_min);
  d.kernel = opt_.force_general_kernel || job_.contact.kernel == "general" ? KernelChoice::general()
                                                                          : KernelChoice::for_scene(law_);

  if (d.smallest.overdamped) {
    throw JobError(format("%s: the smallest pair (r = %.4g) is overdamped: eta = gamma_n/(2 m_red) "
                          "= %.4g >= omega0 = %.4g; gamma_n must be below %.4g",
                          job_.locate("contact.gamma_n").c_str(), d.r_min, d.smallest.eta,
                          d.smallest.omega0, 2.0 * d.smallest.m_red * d.smallest.omega0));
  }
  if (law_.mu > 0 && d.tangential_smallest.overdamped) {
    throw JobError(format("%s: the tangential oscillation of the smallest pair is overdamped "
                          "(eta_t = %.4g >= omega_t = %.4g); gamma_t must be below %.4g",
                          job_.locate("contact.gamma_t").c_str(), d.tangential_smallest.eta,
                          d.tangential_smallest.omega0,
                          2.0 * d.tangential_smallest.m_red * d.tangential_smallest.omega0));
  }
  d.tc_min = d.smallest.tc;
  const bool absolute = job_.time.dt > 0.0;
  d.dt = absolute ? job_.time.dt : job_.time.dt_over_tc * d.tc_min;
  // Stability bound of explicit Verlet, dt < 2 / omega_max, with omega_max^2 <= 2 z k / m_min for
  // a particle with z <= 12 contacts (Gershgorin bound on the stiffness matrix): the pair
  // frequency omega0 of the lightest pair times sqrt(12). Tangential springs couple through
  // rotation with 3.5 kt. Background damping adds dt < 2 m_min / gamma_bt.
  const double omega = std::max(d.smallest.omega0, law_.mu > 0 ? d.tangential_smallest.omega0 : 0.0);
  d.dt_bound = 2.0 / (std::sqrt(12.0) * omega);
  if (damping_.translational > 0) d.dt_bound = std::min(d.dt_bound, 2.0 * d.m_min / damping_.translational);
  const std::string key = absolute ? "time.dt" : "time.dt_over_tc";
  if (!(d.dt <= d.dt_bound) && job_.safety.allow_unstable_dt) {
    log_warn(format("%s: dt = %.4g is above the stability bound %.4g (safety.allow_unstable_dt = true): "
                    "the run is stopped when the growth is detected", job_.locate(key).c_str(), d.dt, d.dt_bound));
  } else if (!(d.dt <= d.dt_bound)) {
    throw JobError(format("%s: dt = %.4g (dt/tc_min = %.4g) is above the stability bound %.4g "
                          "(dt/tc_min = %.4g) for the lightest pair; use a smaller time step",
                          job_.locate(key).c_str(), d.dt, d.dt / d.tc_min, d.dt_bound,
                          d.dt_bound / d.tc_min));
  }
}

// ---------------------------------------------------------------------------------------------
// The boxes and step counts of the phases. A restart plans from the box at which its phase began
// (not from the current box): the same numbers, so the same path, bit for bit. Phases before it
// are done and get no steps.
void Simulation::plan_phases() {
  Vec3 L = phase_box_;
  bool have_reference = has_reference_;
  Vec3 reference = strain_reference_;
  plan_.clear();
  for (size_t k = 0; k < job_.phases.size(); ++k) {
    const io::PhaseSpec& ps = job_.phases[k];
    PhasePlan p;
    p.spec = ps;
    if (k < resume_phase_) {
      p.box_begin = p.box_end = p.box_min = box_.lengths();
      plan_.push_back(p);
      continue;
    }
    p.box_begin = L;
    switch (ps.kind) {
      case io::PhaseKind::Gas:
      case io::PhaseKind::Relax:
        p.box_end = L;
        p.steps = static_cast<std::int64_t>(std::ceil(ps.duration / derived_.dt - 1e-9));
        break;
      case io::PhaseKind::Isotropic: {
        // The volume fraction scales as 1/V: the current one is known from the initial plan.
        const double v_now = particle_volume_ / (L[0] * L[1] * L[2]);
        p.box_end = L * std::cbrt(v_now / ps.volume_fraction);
        p.steps = static_cast<std::int64_t>(std::ceil(ps.duration / derived_.dt - 1e-9));
        break;
      }
      case io::PhaseKind::Deform: {
        if (ps.tau_begin == 0.0 && !(k == resume_phase_ && resuming_ && resume_step_ > 0)) {
          reference = L;
          have_reference = true;
        } else if (!have_reference) {
          throw JobError(format("%s: phase '%s' starts at tau_begin = %g but no earlier deform "
                                "phase starts the cycle at tau = 0 (the reference box is unknown)",
                                job_.locate("phase." + ps.name + ".tau_begin").c_str(),
                                ps.name.c_str(), ps.tau_begin));
        }
        p.cycle.L0 = reference;
        p.cycle.period = ps.period;
        Vec3 wgt(ps.direction[0], ps.direction[1], ps.direction[2]);
        double amp = ps.strain_amplitude;
        if (ps.volume_fraction_max > 0) {
          const double v0 = particle_volume_ / reference.prod();
          if (!(ps.volume_fraction_max > v0)) {
            throw JobError(format("%s: volume_fraction_max = %g must exceed the volume fraction "
                                  "at tau = 0 (%.4g)",
                                  job_.locate("phase." + ps.name + ".volume_fraction_max").c_str(),
                                  ps.volume_fraction_max, v0));
          }
          amp = amplitude_for_volume_ratio(wgt, v0 / ps.volume_fraction_max);
        }
        p.cycle.e = amp * wgt;
        p.box_begin = p.cycle.lengths(ps.tau_begin);
        p.box_end = p.cycle.lengths(ps.tau_end);
        p.steps = static_cast<std::int64_t>(
            std::ceil((ps.tau_end - ps.tau_begin) * ps.period / derived_.dt - 1e-9));
        break;
      }
    }
    p.box_min = p.box_begin.cwiseMin(p.box_end);
    if (ps.kind == io::PhaseKind::Deform && ps.tau_begin < 0.5 && ps.tau_end > 0.5)
      p.box_min = p.box_min.cwiseMin(p.cycle.lengths(0.5));
    L = p.box_end;
    plan_.push_back(p);
  }
}

// ---------------------------------------------------------------------------------------------
std::vector<std::string> Simulation::describe() const {
  std::vector<std::string> out;
  const Derived& d = derived_;
  out.push_back(format("pardem-mpi %s: job %s ('%s') on %d rank(s), decomposition %s",
                       PARDEM_VERSION, job_.file.c_str(), job_.name.c_str(), comm_.size(),
                       dec_->describe().c_str()));
  out.push_back(format("particles: N = %lld, radii [%.4g, %.4g] mean %.4g, density %.6g, "
                       "box %.5g x %.5g x %.5g, volume fraction %.4f",
                       static_cast<long long>(total_particles_), d.r_min, d.r_max, d.r_mean,
                       job_.particles.density, box_.length(0), box_.length(1), box_.length(2),
                       particle_volume_ / box_.volume()));
  out.push_back(format("contact: kn %.6g, kt %.6g, gamma_n %.6g, gamma_t %.6g, mu %.6g; "
                       "background damping %.6g (translation), %.6g (rotation)",
                       law_.kn, law_.kt, law_.gamma_n, law_.gamma_t, law_.mu,
                       damping_.translational, damping_.rotational));
  out.push_back("pair (radii)            tc          e_n       eta/omega0");
  auto row = [&](const char* name, double r, const contact::PairTiming& t) {
    out.push_back(format("%-8s (%5.3g, %5.3g)   %.5g   %.6f   %.4g", name, r, r, t.tc, t.e_n,
                         t.eta / t.omega0));
  };
  row("smallest", d.r_min, d.smallest);
  row("mean", d.r_mean, d.mean);
  row("largest", d.r_max, d.largest);
  out.push_back(format("dt = %.6g = tc_min / %.4g; stability bound dt <= %.4g (tc_min / %.3g)",
                       d.dt, d.tc_min / d.dt, d.dt_bound, d.tc_min / d.dt_bound));
  out.push_back(format("kernel: friction %s, contact damping %s; neighbor skin %.4g",
                       d.kernel.friction ? "on" : "off (mu = 0)",
                       d.kernel.damping ? "on" : "off", job_.neighbors.skin));
  std::int64_t total = 0;
  for (const auto& p : plan_) {
    total += p.steps;
    std::string extra;
    if (p.spec.kind == io::PhaseKind::Deform)
      extra = format(", tau %.3g -> %.3g, period %.6g", p.spec.tau_begin, p.spec.tau_end, p.spec.period);
    out.push_back(format("phase %-10s %-9s %9lld steps (t = %.6g), box %.5g x %.5g x %.5g -> "
                         "%.5g x %.5g x %.5g%s",
                         p.spec.name.c_str(), io::phase_kind_name(p.spec.kind),
                         static_cast<long long>(p.steps), p.steps * d.dt, p.box_begin[0],
                         p.box_begin[1], p.box_begin[2], p.box_end[0], p.box_end[1], p.box_end[2],
                         extra.c_str()));
  }
  out.push_back(format("total: %lld steps (at most; relax phases may end early), %.4g particle-steps",
                       static_cast<long long>(total), static_cast<double>(total) * total_particles_));
  return out;
}

}  // namespace pardem
