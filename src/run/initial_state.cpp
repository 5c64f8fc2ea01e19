// The initial state of a run: a random gas, a particle file (CSV, LAMMPS data) or a checkpoint
// (a restart, or a branch from it), spread over the ranks as rows and sent to their owners.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <numeric>

#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/core/random.hpp"
#include "pardem/io/checkpoint.hpp"
#include "pardem/io/particle_file.hpp"
#include "pardem/parallel/redistribute.hpp"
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
io::ParticleRow row_of(const io::ParticleRecord& r, const Box& box, double density) {
  io::ParticleRow row;
  row.id = r.id;
  row.pos = box.fixed(r.x);
  row.pos_ref = row.pos;
  row.radius = r.radius;
  row.mass = density * sphere_volume(r.radius);
  row.inertia = 0.4 * row.mass * r.radius * r.radius;
  for (int a = 0; a < 3; ++a) {
    row.v[a] = r.v[a];
    row.w[a] = r.w[a];
  }
  return row;
}
}  // namespace

// Every rank generates the same gas (same seed) and keeps every P-th particle.
std::vector<io::ParticleRow> Simulation::gas_rows(Vec3& L) {
  const auto& ps = job_.particles;
  Random rng(ps.seed);
  const double w = ps.polydispersity;
  const double rmin = 2.0 * ps.radius_mean / (1.0 + w), rmax = w * rmin;
  std::vector<io::ParticleRecord> all(static_cast<size_t>(ps.count));
  double vp = 0.0;
  for (auto& r : all) {
    r.radius = w > 1.0 ? rng.uniform(rmin, rmax) : ps.radius_mean;
    vp += sphere_volume(r.radius);
  }
  const Vec3 a(job_.box.aspect[0], job_.box.aspect[1], job_.box.aspect[2]);
  L = a * std::cbrt(vp / job_.phases[0].volume_fraction / (a[0] * a[1] * a[2]));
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
  const double sigma = job_.phases[0].velocity / std::sqrt(3.0);
  Vec3 mean = Vec3::Zero();
  for (auto& r : sorted) {
    r.v = Vec3(rng.normal(), rng.normal(), rng.normal()) * sigma;
    mean += r.v;
  }
  mean /= static_cast<double>(sorted.size());
  rng_state_ = rng.state();
  std::vector<io::ParticleRow> rows;
  for (size_t k = static_cast<size_t>(comm_.rank()); k < sorted.size(); k += static_cast<size_t>(comm_.size())) {
    sorted[k].v -= mean;  // no drift of the whole packing
    rows.push_back(row_of(sorted[k], b, ps.density));
  }
  return rows;
}

// A CSV or LAMMPS data file (read by every rank); its ids are mapped in increasing order to 0..N-1.
std::vector<io::ParticleRow> Simulation::file_rows(const std::string& path, Vec3& L) {
  io::ParticleSet set = io::read_particle_file(path);
  L = set.box;
  std::sort(set.particles.begin(), set.particles.end(),
            [](const io::ParticleRecord& x, const io::ParticleRecord& y) { return x.id < y.id; });
  const Box b(L);
  std::vector<io::ParticleRow> rows;
  const double rho = job_.particles.density;
  for (size_t k = 0; k < set.particles.size(); ++k) {
    io::ParticleRecord& r = set.particles[k];
    if (r.density > 0 && std::abs(r.density - rho) > 1e-12 * rho)
      throw JobError(format("%s: particle %u of %s has density %.10g, the job's particles.density is "
                            "%.10g (one material per job)", job_.locate("particles.density").c_str(),
                            r.id, path.c_str(), r.density, rho));
    r.id = static_cast<GlobalId>(k);
    if (k % static_cast<size_t>(comm_.size()) == static_cast<size_t>(comm_.rank())) rows.push_back(row_of(r, b, rho));
  }
  return rows;
}

// A checkpoint: a restart (RunOptions::restart) continues its phase; a branch (start_from)
// starts the job's first phase from its state.
std::vector<io::ParticleRow> Simulation::checkpoint_rows(const std::string& path, bool restart, Vec3& L,
                                                         std::vector<HistoryRecord>& records) {
  io::RunState st;
  std::vector<io::ParticleRow> rows;
  const io::CheckpointIO io = io::read_checkpoint(comm_, path, st, rows, records);
  timers_.add(Section::IO, io.seconds);
  last_read_ = io;
  L = st.box;
  box_ref_ = Box(st.box_ref);
  strain_reference_ = st.strain_reference;
  has_reference_ = st.has_strain_reference;
  rng_state_ = st.rng;
  from_checkpoint_ = true;
  if (restart) {
    if (st.phase < static_cast<std::int64_t>(job_.phases.size()) &&
        job_.phases[static_cast<size_t>(st.phase)].name != st.phase_name) {
      throw JobError(format("%s: the checkpoint continues phase %lld '%s', but phase %lld of %s is '%s': "
                            "restart with the job that wrote it (or start a new job from it with "
                            "particles.start_from)", path.c_str(), static_cast<long long>(st.phase),
                            st.phase_name.c_str(), static_cast<long long>(st.phase), job_.file.c_str(),
                            job_.phases[static_cast<size_t>(st.phase)].name.c_str()));
    }
    resuming_ = true;
    step_ = st.step;
    time_ = st.time;
    resume_phase_ = static_cast<size_t>(st.phase);
    resume_step_ = st.phase_step;
    phase_box_ = st.phase_box;
    steps_done_ = st.steps_done;
    polar_index_ = static_cast<int>(st.polar_index);
    last_polar_tau_ = st.last_polar_tau;
    max_inertial_ = st.max_inertial;
    checkpoint_dt_ = st.dt;
  }
  return rows;
}

void Simulation::create_initial_state() {
  std::vector<io::ParticleRow> rows;
  std::vector<HistoryRecord> records;
  Vec3 L;
  const bool gas = !job_.phases.empty() && job_.phases[0].kind == io::PhaseKind::Gas && opt_.restart.empty();
  const std::string source = opt_.restart.empty() ? job_.particles.start_from : opt_.restart;
  if (!gas && !source.empty() && !std::filesystem::exists(source)) {
    throw JobError(opt_.restart.empty() ? job_.locate("particles.start_from") + ": no such file " + source
                                        : "--restart " + source + ": no such file");
  }
  if (!opt_.restart.empty() || (!gas && io::is_hdf5_file(source))) {
    rows = checkpoint_rows(source, !opt_.restart.empty(), L, records);
  } else if (gas) {
    rows = gas_rows(L);
  } else {
    rows = file_rows(source, L);
  }
  box_ = Box(L);
  if (!from_checkpoint_) box_ref_ = box_;
  if (!from_checkpoint_) strain_reference_ = L;  // (a checkpoint brings its own, used or not yet)
  if (!resuming_) phase_box_ = L;

  // Global sizes by reductions (exact sums: the plan must not depend on the rank count).
  double rmin = INFINITY, rmax = 0.0;
  std::vector<ExactAccumulator> acc(2);
  for (const auto& r : rows) {
    rmin = std::min(rmin, r.radius);
    rmax = std::max(rmax, r.radius);
    acc[0].add(r.radius);
    acc[1].add(sphere_volume(r.radius));
  }
  comm_.sum_inplace(acc);
  total_particles_ = comm_.sum(static_cast<std::int64_t>(rows.size()));
  derived_.r_min = comm_.min(rmin);
  derived_.r_max = comm_.max(rmax);
  derived_.r_mean = acc[0].value() / static_cast<double>(total_particles_);
  particle_volume_ = acc[1].value();
  check_physics();
  if (resuming_ && checkpoint_dt_ != derived_.dt)
    log_warn(format("restart with dt = %.17g, the checkpoint was written with dt = %.17g: the run "
                    "continues, but not exactly as it would have", derived_.dt, checkpoint_dt_));
  plan_phases();
  setup_decomposition();

  // Rows to their owners.
  const auto mine = send_rows(comm_, rows, [&](const io::ParticleRow& r) { return dec_->owner(r.pos); });
  store_.resize(static_cast<Index>(mine.size()));
  store_.n_owned = static_cast<Index>(mine.size());
  for (size_t k = 0; k < mine.size(); ++k) {
    const io::ParticleRow& r = mine[k];
    const Index i = static_cast<Index>(k);
    store_.gid[i] = r.id;
    store_.key[i] = r.key;
    store_.pos[i] = r.pos;
    store_.pos_ref[i] = r.pos_ref;
    store_.radius[i] = r.radius;
    store_.mass[i] = r.mass;
    store_.inertia[i] = r.inertia;
    store_.inv_mass[i] = 1.0 / r.mass;
    store_.inv_inertia[i] = 1.0 / r.inertia;
    store_.v[i] = store_.vh[i] = store_.vp[i] = Vec3(r.v[0], r.v[1], r.v[2]);
    store_.w[i] = store_.wh[i] = store_.wp[i] = Vec3(r.w[0], r.w[1], r.w[2]);
    store_.f[i] = Vec3(r.f[0], r.f[1], r.f[2]);
    store_.t[i] = Vec3(r.t[0], r.t[1], r.t[2]);
  }
  if (from_checkpoint_) {
    records_ = records_to_owners(records);
    records_pending_ = true;
  }
}

// Contacts read from a checkpoint go to the owners of both their particles. Owners are found
// through a directory distributed by id blocks (no rank holds a global table).
std::vector<HistoryRecord> Simulation::records_to_owners(const std::vector<HistoryRecord>& records) {
  const int P = comm_.size();
  const std::int64_t N = total_particles_;
  struct Owner { GlobalId id; int rank; };
  std::vector<Owner> owned;
  for (Index i = 0; i < store_.n_owned; ++i) owned.push_back({store_.gid[i], comm_.rank()});
  const auto dir_in = send_rows(comm_, owned, [&](const Owner& o) { return block_of(o.id, N, P); });
  const std::int64_t begin = block_begin(N, P, comm_.rank());
  std::vector<int> owner_of(static_cast<size_t>(block_begin(N, P, comm_.rank() + 1) - begin), -1);
  for (const Owner& o : dir_in) owner_of[static_cast<size_t>(o.id - begin)] = o.rank;
  // Each record to the directory blocks of a and of b, tagged with the end it is for.
  struct Tagged { HistoryRecord r; int end; int pad; };
  std::vector<Tagged> tagged;
  for (const HistoryRecord& r : records) {
    tagged.push_back({r, 0, 0});
    tagged.push_back({r, 1, 0});
  }
  const auto at_dir = send_rows(comm_, tagged, [&](const Tagged& t) { return block_of(t.end ? t.r.b : t.r.a, N, P); });
  // ... and on to the owner of that end.
  auto mine = send_rows(comm_, at_dir, [&](const Tagged& t) {
    return owner_of[static_cast<size_t>((t.end ? t.r.b : t.r.a) - begin)];
  });
  std::vector<HistoryRecord> records_here;
  for (const Tagged& t : mine) records_here.push_back(t.r);
  sort_unique(records_here);
  return records_here;
}

}  // namespace pardem
