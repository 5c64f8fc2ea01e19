// Start-up: the derived physics and its checks, the phase plan and the decomposition.
#include <algorithm>
#include <cmath>

#include "pardem/core/constants.hpp"
#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/decomposition/factory.hpp"
#include "pardem/run/phase_kind.hpp"
#include "pardem/run/plan.hpp"

namespace pardem {

namespace {

// A minimize phase grows the ghost layer by twice its migrate_distance (src/run/minimize_phase.cpp):
// that layer must fit the decomposition (the grid's regions, the METIS cells). The same distance
// on every rank count keeps the solves, and so the result, independent of it.
void check_minimize_margins(const io::Job& job, const std::vector<PhasePlan>& plan, const Decomposition& dec,
                            double rc) {
  for (const auto& p : plan) {
    if (!p.kind->minimizes() || p.steps == 0) continue;
    const double layer = rc + 2.0 * p.migrate_distance;
    std::array<double, 3> halo;
    for (int a = 0; a < 3; ++a) halo[a] = layer / p.box_min[a];
    try {
      dec.check_halo(halo);
    } catch (const Error& e) {
      throw JobError(format(
          "%s: %.4g makes the minimiser's ghost layer %.4g (cutoff + 2 x migrate_distance) too "
          "wide (%s): use a smaller migrate_distance or fewer ranks",
          job.locate("phase." + p.spec.name + ".migrate_distance").c_str(), p.migrate_distance, layer, e.what()));
    }
  }
}

// The widest ghost layer of the run: the cutoff, grown by a minimize phase's margin.
double widest_layer(const std::vector<PhasePlan>& plan, double rc) {
  double layer = rc;
  for (const auto& p : plan)
    if (p.kind->minimizes() && p.steps > 0) layer = std::max(layer, rc + 2.0 * p.migrate_distance);
  return layer;
}

}  // namespace

void check_plan_fits(const io::Job& job, const std::vector<PhasePlan>& plan, const Vec3& box, double rc,
                     const Decomposition& dec) {
  Vec3 Lmin = box;
  for (const auto& p : plan) Lmin = Lmin.cwiseMin(p.box_min);
  std::array<double, 3> halo;
  for (int a = 0; a < 3; ++a) {
    if (Lmin[a] < 3.0 * rc)
      throw Error(format("%s: the box becomes %.5g long along %c, less than three neighbor cutoffs (3 x (2 r_max + "
                         "skin) = %.5g)",
                         job.file.c_str(), Lmin[a], "xyz"[a], 3.0 * rc));
    halo[a] = rc / Lmin[a];
  }
  dec.check_halo(halo);
  check_minimize_margins(job, plan, dec, rc);
}

std::unique_ptr<Decomposition> job_decomposition(const io::Job& job, const std::vector<PhasePlan>& plan,
                                                 const Vec3& box, double rc, const Comm& comm) {
  const int size = comm.size();
  // Decomposition: the smallest box of the whole job decides.
  Vec3 Lmin = box;
  for (const auto& p : plan) Lmin = Lmin.cwiseMin(p.box_min);
  for (int a = 0; a < 3; ++a) {
    if (Lmin[a] < 3.0 * rc) {
      throw JobError(
          format("%s: the box becomes %.5g long along %c, less than three neighbor "
                 "cutoffs (3 x (2 r_max + skin) = %.5g): use more particles or a "
                 "smaller deformation",
                 job.file.c_str(), Lmin[a], "xyz"[a], 3.0 * rc));
    }
  }
  const std::array<int, 3> dims = job.decomposition.grid;
  if (dims[0] != 0 && dims[0] * dims[1] * dims[2] != size) {
    throw JobError(format("%s: decomposition.grid %d x %d x %d needs %d ranks, running on %d",
                          job.locate("decomposition.grid").c_str(), dims[0], dims[1], dims[2],
                          dims[0] * dims[1] * dims[2], size));
  } else {
    for (int a = 0; a < 3; ++a)
      if (dims[a] > 1 && Lmin[a] / dims[a] < rc)
        throw JobError(
            format("%s: %d ranks along %c make regions %.4g wide when the box is "
                   "smallest, narrower than the ghost layer %.4g",
                   job.locate("decomposition.grid").c_str(), dims[a], "xyz"[a], Lmin[a] / dims[a], rc));
  }
  DecompositionRequest request;
  request.kind = job.decomposition.kind == io::Job::Decomposition::Kind::Metis ? DecompositionKind::Metis
                                                                             : DecompositionKind::Cartesian;
  request.grid = dims;
  request.smallest_box = Lmin;
  request.cutoff = rc;
  request.layer = widest_layer(plan, rc);
  std::unique_ptr<Decomposition> dec;
  try {
    dec = make_decomposition(request, comm);
  } catch (const JobError&) {
    throw;
  } catch (const Error& e) {
    throw JobError(format("%s: %s", job.locate("decomposition.kind").c_str(), e.what()));
  }
  check_minimize_margins(job, plan, *dec, rc);
  return dec;
}

// ---------------------------------------------------------------------------------------------
Derived derive_physics(const io::Job& job, const ParticleTotals& totals, bool force_general_kernel) {
  const contact::LawParams& law = job.contact.law;
  const BackgroundDamping damping{job.damping.translational, job.damping.rotational};
  const double rho = job.particles.density;
  auto mass = [&](double r) { return rho * sphere_volume(r); };
  Derived d;
  d.r_min = totals.r_min;
  d.r_max = totals.r_max;
  d.r_mean = totals.r_mean;
  d.m_min = mass(d.r_min);
  // Like pairs of the smallest, mean and largest radius. Hertz-Mindlin: at the largest expected
  // impact speed (contact.impact_speed), whose contact is the shortest and stiffest.
  const bool hertz = law.model == contact::Model::HertzMindlin;
  const double v = job.contact.impact_speed;
  auto timing = [&](double r) {
    return hertz ? contact::hertz_timing(law, mass(r), mass(r), r, r, v) : contact::normal_timing(law, mass(r), mass(r));
  };
  d.smallest = timing(d.r_min);
  d.mean = timing(d.r_mean);
  d.largest = timing(d.r_max);
  d.tangential_smallest = hertz ? contact::hertz_tangential_timing(law, d.m_min, d.m_min, d.r_min, d.r_min, v)
                                : contact::tangential_timing(law, d.m_min, d.m_min);
  if (hertz) d.largest_overlap = contact::hertz_max_overlap(law, d.m_min, d.m_min, d.r_min, d.r_min, v) / d.r_min;
  d.kernel =
      force_general_kernel || job.contact.general_kernel ? KernelChoice::general() : KernelChoice::for_scene(law);

  if (d.smallest.overdamped) {
    throw JobError(
        format("%s: the smallest pair (r = %.4g) is overdamped: eta = gamma_n/(2 m_red) "
               "= %.4g >= omega0 = %.4g; gamma_n must be below %.4g",
               job.locate("contact.gamma_n").c_str(), d.r_min, d.smallest.eta, d.smallest.omega0,
               2.0 * d.smallest.m_red * d.smallest.omega0));
  }
  if (law.mu > 0 && d.tangential_smallest.overdamped && hertz) {
    throw JobError(
        format("%s: the tangential oscillation is overdamped at this restitution (eta_t = %.4g >= omega_t = "
               "%.4g: the Tsuji dashpot's ratio is 0.935 * 2 sqrt(5/6) |beta|, below 1 for e > 0.095)",
               job.locate("contact.restitution").c_str(), d.tangential_smallest.eta, d.tangential_smallest.omega0));
  }
  if (law.mu > 0 && d.tangential_smallest.overdamped) {
    throw JobError(
        format("%s: the tangential oscillation of the smallest pair is overdamped "
               "(eta_t = %.4g >= omega_t = %.4g); gamma_t must be below %.4g",
               job.locate("contact.gamma_t").c_str(), d.tangential_smallest.eta, d.tangential_smallest.omega0,
               2.0 * d.tangential_smallest.m_red * d.tangential_smallest.omega0));
  }
  d.tc_min = d.smallest.tc;
  const bool absolute = job.time.dt > 0.0;
  d.dt = absolute ? job.time.dt : job.time.dt_over_tc * d.tc_min;
  // Stability bound of explicit Verlet, dt < 2 / omega_max, with omega_max^2 <= 2 z k / m_min for
  // a particle with z <= 12 contacts (Gershgorin bound on the stiffness matrix): the pair
  // frequency omega0 of the lightest pair times sqrt(12). Tangential springs couple through
  // rotation with 3.5 kt. Background damping adds dt < 2 m_min / gamma_bt.
  double omega = std::max(d.smallest.omega0, law.mu > 0 ? d.tangential_smallest.omega0 : 0.0);
  // Rolling and torsion springs turn the pair against each other: omega^2 = k R*^2 (1/I_i + 1/I_j)
  // = 1.25 k / m for a like pair of solid spheres (I = 0.4 m a^2, R* = a / 2).
  if (law.rolling.on())
    omega = std::max(omega, std::sqrt(1.25 * std::max(law.rolling.kr, law.rolling.ko) / d.m_min));
  d.dt_bound = 2.0 / (std::sqrt(12.0) * omega);
  if (damping.translational > 0) d.dt_bound = std::min(d.dt_bound, 2.0 * d.m_min / damping.translational);
  const std::string key = absolute ? "time.dt" : "time.dt_over_tc";
  if (!(d.dt <= d.dt_bound) && job.safety.allow_unstable_dt) {
    log_warn(
        format("%s: dt = %.4g is above the stability bound %.4g (safety.allow_unstable_dt = true): "
               "the run is stopped when the growth is detected",
               job.locate(key).c_str(), d.dt, d.dt_bound));
  } else if (!(d.dt <= d.dt_bound)) {
    throw JobError(
        format("%s: dt = %.4g (dt/tc_min = %.4g) is above the stability bound %.4g "
               "(dt/tc_min = %.4g) for the lightest pair; use a smaller time step",
               job.locate(key).c_str(), d.dt, d.dt / d.tc_min, d.dt_bound, d.dt_bound / d.tc_min));
  }
  return d;
}

EngineConfig engine_config(const io::Job& job, const Derived& d) {
  EngineConfig c;
  c.law = job.contact.law;
  c.damping = {job.damping.translational, job.damping.rotational};
  c.kernel = d.kernel;
  c.integrator = job.time.integrator == io::Job::Time::Scheme::HalfStep ? Integrator::HalfStep : Integrator::Predictor;
  c.dt = d.dt;
  c.skin = job.neighbors.skin;
  c.r_max = d.r_max;
  c.max_overlap = job.safety.max_overlap;
  c.tc_min = d.tc_min;
  const auto& dec = job.decomposition;
  c.rebalance_threshold =
      dec.kind == io::Job::Decomposition::Kind::Metis && dec.rebalance ? dec.rebalance_threshold : 0.0;
  return c;
}

// ---------------------------------------------------------------------------------------------
// The boxes and step counts of the phases. A restart plans from the box at which its phase began
// (not from the current box): the same numbers, so the same path, bit for bit. Phases before it
// are done and get no steps.
std::vector<PhasePlan> plan_phases(const io::Job& job, const Derived& derived, const RunProgress& progress,
                                   double particle_volume, const Vec3& current) {
  Vec3 L = progress.at.box;
  PlanContext c{job, derived, particle_volume, false, progress.test.reference, progress.test.started};
  const size_t resume_phase = progress.resume.phase;
  std::vector<PhasePlan> plan;
  for (size_t k = 0; k < job.phases.size(); ++k) {
    PhasePlan p;
    p.spec = job.phases[k];
    p.kind = &phase_kind(p.spec.kind);
    if (k < resume_phase) {
      p.box_begin = p.box_end = p.box_min = current;
      plan.push_back(p);
      continue;
    }
    p.box_begin = L;
    p.box_min = Vec3::Constant(INFINITY);
    c.resumed_inside = k == resume_phase && progress.resume.resuming && progress.resume.step > 0;
    p.kind->plan(c, p);
    p.box_min = p.box_min.cwiseMin(p.box_begin).cwiseMin(p.box_end);
    L = p.box_end;
    plan.push_back(p);
  }
  return plan;
}

}  // namespace pardem
