// The initial state of a run: a random gas, a particle file (CSV, LAMMPS data) or a checkpoint
// (a restart, or a branch from it), spread over the ranks as rows and sent to their owners.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <numeric>

#include "lattice_gas.hpp"
#include "pardem/box/box.hpp"
#include "pardem/core/constants.hpp"
#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/core/random.hpp"
#include "pardem/io/checkpoint.hpp"
#include "pardem/io/input_file.hpp"
#include "pardem/io/particle_file.hpp"
#include "pardem/neighbors/pair_list.hpp"
#include "pardem/run/checkpointer.hpp"
#include "pardem/run/initial_state.hpp"
#include "pardem/run/phase_kind.hpp"

namespace pardem {

namespace {
// Random sequential addition of non-overlapping spheres in a periodic box (identical on every
// rank: the same seed gives the same sequence).
void place_randomly(std::vector<io::ParticleRecord>& p, const Vec3& L, Random& rng) {
  const double rmax =
      std::max_element(p.begin(), p.end(), [](auto& a, auto& b) { return a.radius < b.radius; })->radius;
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
              const Vec3 d = minimum_image(x - p[j].x, L);
              const double R = p[idx].radius + p[j].radius;
              if (d.squaredNorm() < R * R) {
                ok = false;
                break;
              }
            }
          }
      if (!ok) continue;
      p[idx].x = x;
      cells[c[0] + nc[0] * (c[1] + nc[1] * c[2])].push_back(static_cast<int>(idx));
      placed = true;
    }
    if (!placed) {
      throw JobError(
          format("gas phase: could not place particle %zu of %zu without overlap; lower "
                 "the gas volume_fraction",
                 idx + 1, p.size()));
    }
  }
}

ParticleRow row_of(const io::ParticleRecord& r, const Box& box, double density) {
  ParticleRow row;
  row.id = r.id;
  row.pos = box.fixed(r.x);
  row.pos_ref = row.pos;
  row.radius = r.radius;
  row.mass = density * sphere_volume(r.radius);
  row.inertia = 0.4 * row.mass * r.radius * r.radius;
  row.v = r.v;
  row.w = r.w;
  return row;
}

// Every rank generates the same gas (same seed) and keeps every P-th particle.
std::vector<ParticleRow> gas_rows(const Comm& comm, const io::Job& job, Vec3& L,
                                  std::array<std::uint64_t, 4>& rng_state) {
  const auto& ps = job.particles;
  Random rng(ps.seed);
  const double w = ps.polydispersity;
  const double rmin = 2.0 * ps.radius_mean / (1.0 + w), rmax = w * rmin;
  std::vector<io::ParticleRecord> all(static_cast<size_t>(ps.count));
  double vp = 0.0;
  for (auto& r : all) {
    r.radius = w > 1.0 ? rng.uniform(rmin, rmax) : ps.radius_mean;
    vp += sphere_volume(r.radius);
  }
  const Vec3 a(job.box.aspect[0], job.box.aspect[1], job.box.aspect[2]);
  L = a * std::cbrt(vp / job.phases[0].number("volume_fraction") / (a[0] * a[1] * a[2]));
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
  const double sigma = job.phases[0].number("velocity") / std::sqrt(3.0);
  Vec3 mean = Vec3::Zero();
  for (auto& r : sorted) {
    r.v = Vec3(rng.normal(), rng.normal(), rng.normal()) * sigma;
    mean += r.v;
  }
  mean /= static_cast<double>(sorted.size());
  rng_state = rng.state();
  std::vector<ParticleRow> rows;
  for (size_t k = static_cast<size_t>(comm.rank()); k < sorted.size(); k += static_cast<size_t>(comm.size())) {
    sorted[k].v -= mean;  // no drift of the whole packing
    rows.push_back(row_of(sorted[k], b, ps.density));
  }
  return rows;
}

// The lattice gas (lattice_gas.cpp): this rank's share only. The run's random state (for what
// draws after the gas, none today) is the seed's, as after no draw.
std::vector<ParticleRow> lattice_rows(const Comm& comm, const io::Job& job, Vec3& L,
                                      std::array<std::uint64_t, 4>& rng_state) {
  const std::vector<io::ParticleRecord> mine = lattice_gas(comm, job, L);
  const Box b(L);
  std::vector<ParticleRow> rows;
  rows.reserve(mine.size());
  for (const auto& r : mine) rows.push_back(row_of(r, b, job.particles.density));
  rng_state = Random(job.particles.seed).state();
  return rows;
}

// Every rank has the same verdict on a read: the message of the lowest rank that failed.
void agree_on_read(const Comm& comm, const Error* mine) {
  const std::int64_t first = -comm.max(-static_cast<std::int64_t>(mine ? comm.rank() : comm.size()));
  if (first == comm.size()) return;
  std::string what = mine ? mine->what() : "";
  int n[2] = {mine ? mine->status() : 0, static_cast<int>(what.size())};
  MPI_Bcast(n, 2, MPI_INT, static_cast<int>(first), comm.raw());
  what.resize(static_cast<size_t>(n[1]));
  MPI_Bcast(what.data(), n[1], MPI_CHAR, static_cast<int>(first), comm.raw());
  if (n[0] == kExitUsage) throw JobError(what);
  throw Error(what, n[0]);
}

// A CSV or LAMMPS data file, read by the ranks together (particle_file.hpp): each ends with a
// block of the particles in increasing id order, places first .. first + n - 1; that place is the
// id they get (0..N-1). (Where a row starts does not matter: the engine sends it to its owner.)
std::vector<ParticleRow> file_rows(const Comm& comm, const io::Job& job, const std::string& path, Vec3& L) {
  io::ParticleSet set;
  std::unique_ptr<Error> failed;
  try {
    set = io::read_particle_file(path, comm);
  } catch (const Error& e) {
    failed = std::make_unique<Error>(e);
  }
  agree_on_read(comm, failed.get());
  L = set.box;
  std::sort(set.particles.begin(), set.particles.end(),
            [](const io::ParticleRecord& x, const io::ParticleRecord& y) { return x.id < y.id; });
  const Box b(L);
  const double rho = job.particles.density;
  constexpr std::int64_t kNone = std::numeric_limits<std::int64_t>::max();
  std::int64_t mine = kNone;  // the smallest file id of another density
  double density = -INFINITY;
  for (const io::ParticleRecord& r : set.particles)
    if (r.density > 0 && std::abs(r.density - rho) > 1e-12 * rho && r.id < mine) mine = r.id, density = r.density;
  const std::int64_t bad = -comm.max(-mine);
  density = comm.max(mine == bad ? density : -INFINITY);
  if (bad != kNone)
    throw JobError(
        format("%s: particle %lld of %s has density %.10g, the job's particles.density is %.10g (one "
               "material per job)",
               job.locate("particles.density").c_str(), static_cast<long long>(bad), path.c_str(), density, rho));
  std::vector<ParticleRow> rows;
  for (size_t j = 0; j < set.particles.size(); ++j) {
    io::ParticleRecord& r = set.particles[j];
    r.id = static_cast<GlobalId>(set.first + static_cast<std::int64_t>(j));
    rows.push_back(row_of(r, b, rho));
  }
  return rows;
}

}  // namespace

InitialState initial_state(const Comm& comm, const io::Job& job, const std::string& restart, RunProgress& progress,
                           std::int64_t& step, double& time) {
  InitialState init;
  Vec3& L = init.box;
  const bool gas = !job.phases.empty() && phase_kind(job.phases[0].kind).info().creates_particles && restart.empty();
  const std::string source = restart.empty() ? job.particles.start_from : restart;
  // A device, a pipe or a directory is refused before anything opens it (issue 34).
  if (const std::string why = gas || source.empty() ? "" : io::input_file_problem(source); !why.empty()) {
    const std::string what = why == "no such file" ? "no such file " + source : source + " " + why;
    throw JobError(restart.empty() ? job.locate("particles.start_from") + ": " + what
                                   : "--restart " + source + ": " + why);
  }
  if (!restart.empty() || (!gas && io::is_hdf5_file(source))) {
    // A checkpoint: a restart continues its phase; a branch (start_from) starts the job's first
    // phase from its state.
    io::RunState st;
    init.read = io::read_checkpoint(comm, source, st, init.rows, init.records);
    L = st.box;
    init.box_ref = st.box_ref;
    restore_progress(job, source, st, !restart.empty(), progress, step, time);
  } else if (gas) {
    init.rows = job.particles.generator == io::Job::Particles::Generator::Lattice
                    ? lattice_rows(comm, job, L, progress.rng)
                    : gas_rows(comm, job, L, progress.rng);
  } else {
    init.rows = file_rows(comm, job, source, L);
  }
  if (!progress.resume.from_checkpoint) {
    init.box_ref = L;
    progress.test.reference = L;  // (a checkpoint brings its own, used or not yet)
  }
  if (!progress.resume.resuming) progress.at.box = L;
  return init;
}

ParticleTotals particle_totals(const Comm& comm, const std::vector<ParticleRow>& rows) {
  ParticleTotals t;
  double rmin = INFINITY, rmax = 0.0;
  std::vector<ExactAccumulator> acc(2);
  for (const auto& r : rows) {
    rmin = std::min(rmin, r.radius);
    rmax = std::max(rmax, r.radius);
    acc[0].add(r.radius);
    acc[1].add(sphere_volume(r.radius));
  }
  comm.sum_inplace(acc);
  t.count = comm.sum(static_cast<std::int64_t>(rows.size()));
  t.r_min = comm.min(rmin);
  t.r_max = comm.max(rmax);
  t.r_mean = acc[0].value() / static_cast<double>(t.count);
  t.volume = acc[1].value();
  return t;
}

}  // namespace pardem
