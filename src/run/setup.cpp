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

// Random sequential addition of non-overlapping spheres in a periodic box (identical on every
// rank: the same seed gives the same sequence).
void place_randomly(std::vector<io::ParticleRecord>& p, const Vec3& L, Random& rng) {
  const double rmax = std::max_element(p.begin(), p.end(), [](auto& a, auto& b) {
                        return a.radius < b.radius;
                      })->radius;
  int nc[3];
  for (int a = 0; a < 3; ++a) nc[a] = std::max(1, static_cast<int>(L[a] / (2.0 * rmax)));
  std::vector<std::vector<int>> cells(static_cast<size_t>(nc[0]) * nc[1] * nc[2]);
  auto cell_of = [&](const Vec3& x, int c[3]) {
    for (int a = 0; a < 3; ++a) c[a] = std::min(nc[a] - 1, static_cast<int>(x[a] / L[a] * nc[a]));
  };
  // Largest first: RSA of a polydisperse set jams much later that way.
  std::vector<size_t> order(p.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return p[a].radius > p[b].radius; });
  for (size_t idx : order) {
    bool placed = false;
    for (int attempt = 0; attempt < 100000 && !placed; ++attempt) {
      const Vec3 x(rng.uniform() * L[0], rng.uniform() * L[1], rng.uniform() * L[2]);
      int c[3];
      cell_of(x, c);
      bool ok = true;  // (grids under 3 cells revisit cells: harmless, the test is the same)
      for (int dz = -1; dz <= 1 && ok; ++dz)
        for (int dy = -1; dy <= 1 && ok; ++dy)
          for (int dx = -1; dx <= 1 && ok; ++dx) {
            const int q[3] = {(c[0] + dx + nc[0]) % nc[0], (c[1] + dy + nc[1]) % nc[1], (c[2] + dz + nc[2]) % nc[2]};
            for (int j : cells[q[0] + nc[0] * (q[1] + nc[1] * q[2])]) {
              Vec3 d = x - p[j].x;
              for (int a = 0; a < 3; ++a) d[a] -= L[a] * std::round(d[a] / L[a]);
              const double R = p[idx].radius + p[j].radius;
              if (d.squaredNorm() < R * R) { ok = false; break; }
            }
          }
      if (!ok) continue;
      p[idx].x = x;
      cells[c[0] + nc[0] * (c[1] + nc[1] * c[2])].push_back(static_cast<int>(idx));
      placed = true;
    }
    if (!placed) {
      throw JobError(format("gas phase: could not place particle %zu of %zu without overlap; lower "
                            "the gas volume_fraction", idx + 1, p.size()));
    }
  }
}
}  // namespace

// ---------------------------------------------------------------------------------------------
void Simulation::create_initial_state() {
  std::vector<io::ParticleRecord> all;
  Vec3 L;
  const bool gas = !job_.phases.empty() && job_.phases[0].kind == io::PhaseKind::Gas;
  Random rng(job_.particles.seed);
  if (gas) {
    const auto& ps = job_.particles;
    const double w = ps.polydispersity;
    const double rmin = 2.0 * ps.radius_mean / (1.0 + w), rmax = w * rmin;
    all.resize(static_cast<size_t>(ps.count));
    double vp = 0.0;
    for (auto& r : all) {
      r.radius = w > 1.0 ? rng.uniform(rmin, rmax) : ps.radius_mean;
      vp += sphere_volume(r.radius);
    }
    const Vec3 a(job_.box.aspect[0], job_.box.aspect[1], job_.box.aspect[2]);
    const double scale = std::cbrt(vp / job_.phases[0].volume_fraction / (a[0] * a[1] * a[2]));
    L = a * scale;
    place_randomly(all, L, rng);
    // Ids in spatial (Morton) order: memory order then follows space, for cache locality.
    std::vector<std::pair<std::uint64_t, size_t>> code(all.size());
    const Box b(L);
    for (size_t i = 0; i < all.size(); ++i) code[i] = {spatial_key(b.fixed(all[i].x), 0), i};
    std::stable_sort(code.begin(), code.end());
    std::vector<io::ParticleRecord> sorted(all.size());
    for (size_t k = 0; k < all.size(); ++k) {
      sorted[k] = all[code[k].second];
      sorted[k].id = static_cast<GlobalId>(k);
    }
    all.swap(sorted);
    const double sigma = job_.phases[0].velocity / std::sqrt(3.0);
    Vec3 mean = Vec3::Zero();
    for (auto& r : all) {
      r.v = Vec3(rng.normal(), rng.normal(), rng.normal()) * sigma;
      mean += r.v;
    }
    mean /= static_cast<double>(all.size());
    for (auto& r : all) r.v -= mean;  // no drift of the whole packing
  } else {
    io::ParticleSet set = io::read_particle_csv(job_.particles.start_from);
    L = set.box;
    all = std::move(set.particles);
  }
  box_ = Box(L);
  box_ref_ = box_;
  strain_reference_ = L;

  // Derived physics from the actual radii.
  double rmin = INFINITY, rmax = 0.0, rsum = 0.0;
  for (const auto& r : all) {
    rmin = std::min(rmin, r.radius);
    rmax = std::max(rmax, r.radius);
    rsum += r.radius;
  }
  derived_.r_min = rmin;
  derived_.r_max = rmax;
  derived_.r_mean = rsum / static_cast<double>(all.size());
  double vp = 0.0;
  for (const auto& r : all) vp += sphere_volume(r.radius);
  total_particles_ = static_cast<std::int64_t>(all.size());
  initial_volume_fraction_ = vp / box_.volume();
  check_physics();
  plan_phases();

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

  // Keep the particles this rank owns.
  for (const auto& r : all) {
    const FixedPos p = box_.fixed(r.x);
    if (dec_->owner(p) != comm_.rank()) continue;
    const Index i = store_.size();
    store_.resize(i + 1);
    store_.n_owned = i + 1;
    store_.gid[i] = r.id;
    store_.pos[i] = p;
    store_.pos_ref[i] = p;
    store_.radius[i] = r.radius;
    store_.mass[i] = job_.particles.density * sphere_volume(r.radius);
    store_.inertia[i] = 0.4 * store_.mass[i] * r.radius * r.radius;
    store_.inv_mass[i] = 1.0 / store_.mass[i];
    store_.inv_inertia[i] = 1.0 / store_.inertia[i];
    store_.v[i] = store_.vh[i] = store_.vp[i] = r.v;
    store_.w[i] = store_.wh[i] = store_.wp[i] = r.w;
    store_.f[i] = store_.t[i] = Vec3::Zero();
  }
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
  d.kernel = opt_.force_general_kernel ? KernelChoice::general() : KernelChoice::for_scene(law_);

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
  if (!(d.dt <= d.dt_bound)) {
    throw JobError(format("%s: dt = %.4g (dt/tc_min = %.4g) is above the stability bound %.4g "
                          "(dt/tc_min = %.4g) for the lightest pair; use a smaller time step",
                          job_.locate(key).c_str(), d.dt, d.dt / d.tc_min, d.dt_bound,
                          d.dt_bound / d.tc_min));
  }
}

// ---------------------------------------------------------------------------------------------
void Simulation::plan_phases() {
  Vec3 L = box_.lengths();
  bool have_reference = false;
  Vec3 reference = L;
  plan_.clear();
  for (size_t k = 0; k < job_.phases.size(); ++k) {
    const io::PhaseSpec& ps = job_.phases[k];
    PhasePlan p;
    p.spec = ps;
    p.box_begin = L;
    switch (ps.kind) {
      case io::PhaseKind::Gas:
      case io::PhaseKind::Relax:
        p.box_end = L;
        p.steps = static_cast<std::int64_t>(std::ceil(ps.duration / derived_.dt - 1e-9));
        break;
      case io::PhaseKind::Isotropic: {
        // The volume fraction scales as 1/V: the current one is known from the initial plan.
        const double v_now = initial_volume_fraction_ * box_.volume() / (L[0] * L[1] * L[2]);
        p.box_end = L * std::cbrt(v_now / ps.volume_fraction);
        p.steps = static_cast<std::int64_t>(std::ceil(ps.duration / derived_.dt - 1e-9));
        break;
      }
      case io::PhaseKind::Deform: {
        if (ps.tau_begin == 0.0) {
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
          const double v0 = initial_volume_fraction_ * box_.volume() / reference.prod();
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
                       initial_volume_fraction_));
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
