// The Engine built from rows in memory (no job file, no particle file, nothing on disk): a
// two-particle collision against the analytic contact time and restitution, a lattice's exact
// elastic energy and virial, the switch to another decomposition, and the minimiser's frozen
// ownership seams, each on 1-3 ranks.
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>

#include "pardem/core/constants.hpp"
#include "pardem/core/random.hpp"
#include "pardem/decomposition/factory.hpp"
#include "pardem/engine/engine.hpp"

using namespace pardem;

namespace {

constexpr double kRho = 2000.0;

ParticleRow row_at(const Box& box, GlobalId id, double a, const Vec3& x, const Vec3& v = Vec3::Zero()) {
  ParticleRow r;
  r.id = id;
  r.radius = a;
  r.pos = r.pos_ref = box.fixed(x);
  r.mass = kRho * sphere_volume(a);
  r.inertia = 0.4 * r.mass * a * a;
  for (int k = 0; k < 3; ++k) r.v[k] = v[k];
  return r;
}

EngineConfig config_for(const contact::LawParams& law, double dt, double skin, double r_max) {
  EngineConfig c;
  c.law = law;
  c.kernel = KernelChoice::for_scene(law);
  c.dt = dt;
  c.skin = skin;
  c.r_max = r_max;
  c.tc_min = dt;
  return c;
}

std::unique_ptr<Decomposition> grid(const Comm& comm, std::array<int, 3> dims, const Vec3& box, double cutoff) {
  DecompositionRequest req;
  req.grid = dims;
  req.smallest_box = box;
  req.cutoff = cutoff;
  return make_decomposition(req, comm);
}

// Every particle's (id -> position, velocity, force) on every rank.
struct Snapshot {
  std::vector<GlobalId> id;
  std::vector<double> data;  // 9 per particle, by id
};
Snapshot gather(const Engine& e) {
  std::vector<double> mine;
  std::vector<int> ids;
  const ParticleStore& s = e.store();
  for (Index i = 0; i < s.n_owned; ++i) {
    ids.push_back(static_cast<int>(s.gid[i]));
    const Vec3 x = e.box().position(s.pos[i]), f = s.force(i);
    for (const Vec3* v : {&x, &s.v[i], &f}) mine.insert(mine.end(), v->data(), v->data() + 3);
  }
  const int P = e.comm().size();
  int n = static_cast<int>(ids.size());
  std::vector<int> counts(static_cast<size_t>(P)), displs(static_cast<size_t>(P));
  MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, e.comm().raw());
  int total = 0;
  for (int r = 0; r < P; ++r) {
    displs[r] = total;
    total += counts[r];
  }
  std::vector<int> all_ids(static_cast<size_t>(total));
  MPI_Allgatherv(ids.data(), n, MPI_INT, all_ids.data(), counts.data(), displs.data(), MPI_INT, e.comm().raw());
  std::vector<int> c9 = counts, d9 = displs;
  for (int r = 0; r < P; ++r) {
    c9[r] *= 9;
    d9[r] *= 9;
  }
  std::vector<double> all(static_cast<size_t>(9 * total));
  MPI_Allgatherv(mine.data(), 9 * n, MPI_DOUBLE, all.data(), c9.data(), d9.data(), MPI_DOUBLE, e.comm().raw());
  Snapshot out;
  out.id.resize(static_cast<size_t>(total));
  out.data.resize(all.size());
  for (int k = 0; k < total; ++k) {
    const size_t at = static_cast<size_t>(all_ids[k]);
    out.id[at] = static_cast<GlobalId>(all_ids[k]);
    std::copy(all.begin() + 9 * k, all.begin() + 9 * k + 9, out.data.begin() + 9 * static_cast<std::ptrdiff_t>(at));
  }
  return out;
}

// A simple cubic lattice n^3 of radius a, spacing d < 2a, with random velocities of rms `speed`;
// rank 0 holds every row (the Engine sends them to their owners).
std::vector<ParticleRow> lattice_rows(const Comm& comm, const Box& box, int n, double a, double d, double speed) {
  std::vector<ParticleRow> rows;
  if (!comm.root()) return rows;
  Random rng(7);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Vec3 v = speed * Vec3(rng.normal(), rng.normal(), rng.normal());
        rows.push_back(
            row_at(box, static_cast<GlobalId>(rows.size()), a, Vec3((i + 0.5) * d, (j + 0.5) * d, (k + 0.5) * d), v));
      }
  return rows;
}

const contact::LawParams kLaw = contact::linear_law(1e5, 2e4, 100, 20, 0.1);

}  // namespace

// Normal impact of two spheres: tc = pi / sqrt(omega0^2 - eta^2), e_n = exp(-eta tc).
TEST(Engine, TwoParticleCollisionFromRowsGivesAnalyticContactTimeAndRestitution) {
  Comm comm;
  const double a0 = 0.8, a1 = 1.2, speed = 0.1, gap = 0.01;
  const auto timing = contact::normal_timing(kLaw, kRho * sphere_volume(a0), kRho * sphere_volume(a1));
  const double dt = timing.tc / 2000.0;
  const Box box(Vec3(20, 20, 20));
  std::vector<ParticleRow> rows;
  if (comm.rank() == comm.size() - 1) {  // (any rank may hold the rows)
    rows.push_back(row_at(box, 0, a0, Vec3(10 + 0.5 * (a0 + a1 + gap), 10, 10), Vec3(-speed / 2, 0, 0)));
    rows.push_back(row_at(box, 1, a1, Vec3(10 - 0.5 * (a0 + a1 + gap), 10, 10), Vec3(speed / 2, 0, 0)));
  }
  const EngineConfig cfg = config_for(kLaw, dt, 0.05, a1);
  Engine e(comm, cfg, grid(comm, {0, 0, 0}, box.lengths(), 2 * a1 + 0.05), box, box, rows, {}, EngineStart::Fresh);
  ASSERT_EQ(e.total_particles(), 2);
  auto overlap_and_dv = [&](double& dv) {
    const Snapshot s = gather(e);
    const Vec3 x0(s.data[0], s.data[1], s.data[2]), x1(s.data[9], s.data[10], s.data[11]);
    dv = s.data[3] - s.data[12];
    return a0 + a1 - (x0 - x1).norm();
  };
  double dv_before = 0, dv = 0;
  double prev = overlap_and_dv(dv_before), t_prev = e.time(), t_in = -1, tc = -1, dv_after = 0;
  for (int k = 0; k < 100000 && tc < 0; ++k) {
    e.step(box.lengths(), false);
    const double now = overlap_and_dv(dv), t = e.time();
    if (prev <= 0 && now > 0) t_in = t_prev + (t - t_prev) * (-prev) / (now - prev);
    if (t_in >= 0 && prev > 0 && now <= 0) {
      tc = t_prev + (t - t_prev) * prev / (prev - now) - t_in;
      dv_after = dv;
    }
    prev = now;
    t_prev = t;
  }
  ASSERT_GT(tc, 0) << "the particles never separated";
  EXPECT_NEAR(tc / timing.tc, 1.0, 2e-4);
  EXPECT_NEAR(-dv_after / dv_before, timing.e_n, 1e-5);
}

namespace {
// An engine on a simple cubic lattice of n^3 spheres of radius a at spacing d, at rest.
std::unique_ptr<Engine> lattice_engine(const Comm& comm, int n, double a, double d) {
  const Box box(Vec3(n * d, n * d, n * d));
  const double tc = contact::normal_timing(kLaw, kRho * sphere_volume(a), kRho * sphere_volume(a)).tc;
  return std::make_unique<Engine>(comm, config_for(kLaw, tc / 50, 0.2, a),
                                  grid(comm, {0, 0, 0}, box.lengths(), 2 * a + 0.2), box, box,
                                  lattice_rows(comm, box, n, a, d, 0.0), std::vector<HistoryRecord>{},
                                  EngineStart::Fresh);
}
}  // namespace

// A simple cubic lattice with every neighbor pair overlapping by delta = 2a - d: 3 N contacts,
// elastic energy 3 N kn delta^2 / 2 and virial trace 3 N kn delta d (sums exact over ranks), no
// net force on any particle.
TEST(Engine, LatticeFromRowsHasExactElasticEnergyAndVirial) {
  Comm comm;
  const int n = 6;
  const double a = 1.0, d = 1.98, delta = 2 * a - d;
  const auto engine = lattice_engine(comm, n, a, d);
  Engine& e = *engine;
  const ContactSums s = e.contact_sums();
  const double N = n * n * n;
  EXPECT_EQ(s.contacts, 3 * n * n * n);
  EXPECT_NEAR(s.elastic_normal, 3 * N * 0.5 * kLaw.kn * delta * delta, 1e-9 * s.elastic_normal);
  EXPECT_NEAR(s.virial.trace(), 3 * N * kLaw.kn * delta * d, 1e-9 * s.virial.trace());
  EXPECT_NEAR(s.virial(0, 1), 0.0, 1e-9);
  for (double f : e.owned_forces()) EXPECT_NEAR(f, 0.0, 1e-9);
  // The same bits on any rank count: compare with the value of one rank computed here alone.
  double mine = s.elastic_normal, lo = mine, hi = mine;
  MPI_Allreduce(&mine, &lo, 1, MPI_DOUBLE, MPI_MIN, comm.raw());
  MPI_Allreduce(&mine, &hi, 1, MPI_DOUBLE, MPI_MAX, comm.raw());
  EXPECT_EQ(lo, hi);
}

// The memory account (the final report's "memory by structure"): each structure holds at least
// its live elements, and the account names each structure once.
TEST(Engine, MemoryAccountCoversTheLiveStructures) {
  Comm comm;
  const auto engine = lattice_engine(comm, 6, 1.0, 1.98);
  Engine& e = *engine;
  std::map<std::string, std::int64_t> parts;
  for (const auto& [name, bytes] : e.memory()) {
    EXPECT_TRUE(parts.emplace(name, bytes).second) << name << " twice";
    EXPECT_GE(bytes, 0) << name;
  }
  const std::int64_t per_particle = static_cast<std::int64_t>(e.store().packed_size(~0u));
  EXPECT_GE(parts.at("store"), e.store().size() * per_particle);
  EXPECT_GE(per_particle, 292);  // the fields of docs/performance.md "Memory"
  const std::int64_t per_entry = 2 * sizeof(Index) + sizeof(Vec3) + 1;
  EXPECT_GE(parts.at("pair list"), static_cast<std::int64_t>(e.pairs().size()) * per_entry);
  EXPECT_GT(e.pairs().size(), 0u);
  EXPECT_GT(parts.at("force scratch"), 0);
}

// Switching to another decomposition at step k gives the trajectory of a run that used that
// decomposition from the start and rebuilt at step k: bit for bit.
TEST(Engine, SwitchingDecompositionKeepsTheTrajectoryBitwise) {
  Comm comm;
  const int n = 6, P = comm.size();
  const double a = 1.0, d = 1.98;
  const Box box(Vec3(n * d, n * d, n * d));
  const double tc = contact::normal_timing(kLaw, kRho * sphere_volume(a), kRho * sphere_volume(a)).tc;
  const EngineConfig cfg = config_for(kLaw, tc / 50, 0.2, a);
  const double rc = 2 * a + 0.2;
  auto run = [&](std::array<int, 3> first, std::array<int, 3> then, bool do_switch) {
    Engine e(comm, cfg, grid(comm, first, box.lengths(), rc), box, box, lattice_rows(comm, box, n, a, d, 0.02), {},
             EngineStart::Fresh);
    for (int k = 0; k < 60; ++k) {
      if (k == 25) {
        if (do_switch)
          e.switch_decomposition(grid(comm, then, box.lengths(), rc));
        else
          e.rebuild();
      }
      e.step(box.lengths() * (1.0 - 1e-5 * k), false);
    }
    EXPECT_GT(e.rebuilds(), 1);
    return gather(e);
  };
  const Snapshot a_run = run({P, 1, 1}, {1, 1, P}, true);
  const Snapshot b_run = run({1, 1, P}, {1, 1, P}, false);
  ASSERT_EQ(a_run.data.size(), b_run.data.size());
  size_t differ = 0;
  for (size_t k = 0; k < a_run.data.size(); ++k) differ += a_run.data[k] != b_run.data[k];
  EXPECT_EQ(differ, 0u);
  double motion = 0;  // (the lattice vibrates: the comparison is not of a static state)
  for (size_t k = 0; k < a_run.data.size(); k += 9) motion += std::abs(a_run.data[k + 3]);
  EXPECT_GT(motion, 0.0);
}

// A minimiser's seams: owned positions out, displaced, ghosts and pair list refreshed without
// migration, forces out. They match a full migrating rebuild of the same positions bitwise,
// and the elastic energy changes by -F.dx to first order.
TEST(Engine, FrozenOwnershipRefreshMatchesMigratingRebuild) {
  Comm comm;
  const int n = 6;
  const double a = 1.0, d = 1.98;
  const Box box(Vec3(n * d, n * d, n * d));
  const double tc = contact::normal_timing(kLaw, kRho * sphere_volume(a), kRho * sphere_volume(a)).tc;
  const EngineConfig cfg = config_for(kLaw, tc / 50, 0.2, a);
  Engine e(comm, cfg, grid(comm, {0, 0, 0}, box.lengths(), 2 * a + 0.2), box, box,
           lattice_rows(comm, box, n, a, d, 0.0), {}, EngineStart::Fresh);
  const std::vector<GlobalId> ids = e.owned_ids();
  std::vector<double> x = e.owned_positions();
  const double e0 = e.contact_sums().elastic_normal;
  // Displace every particle by a pseudo-random amount up to 0.15 (beyond the skin / 2: a rebuild).
  std::vector<double> dx(x.size());
  for (size_t i = 0; i < ids.size(); ++i) {
    Random rng(1000 + ids[i]);
    for (int k = 0; k < 3; ++k) dx[3 * i + k] = 0.15 * (2 * rng.uniform() - 1);
  }
  const std::int64_t before = e.rebuilds();
  e.displace_owned(dx);
  e.refresh();
  EXPECT_EQ(e.rebuilds(), before + 1);
  EXPECT_EQ(e.owned_ids(), ids);  // ownership and order frozen
  e.evaluate_forces(true);
  const double e1 = e.contact_sums().elastic_normal;
  std::map<GlobalId, std::array<double, 3>> frozen;
  const std::vector<double> f = e.owned_forces();
  for (size_t i = 0; i < ids.size(); ++i) frozen[ids[i]] = {f[3 * i], f[3 * i + 1], f[3 * i + 2]};
  // The same positions after a migrating rebuild give the same forces, bit for bit.
  e.migrate();
  e.evaluate_forces(true);
  EXPECT_EQ(e.contact_sums().elastic_normal, e1);
  const std::vector<GlobalId> ids2 = e.owned_ids();
  const std::vector<double> f2 = e.owned_forces();
  int compared = 0, differ = 0;
  for (size_t i = 0; i < ids2.size(); ++i) {
    const auto it = frozen.find(ids2[i]);
    if (it == frozen.end()) continue;  // moved here from another rank
    ++compared;
    for (int k = 0; k < 3; ++k) differ += it->second[k] != f2[3 * i + k];
  }
  EXPECT_GT(compared, 0);
  EXPECT_EQ(differ, 0);
  // Small steps: the energy change follows the forces (gradient = -F).
  std::vector<double> small(f2.size());
  for (size_t k = 0; k < f2.size(); ++k) small[k] = 1e-7 * f2[k];
  double mine = 0, predicted = 0;
  for (size_t k = 0; k < f2.size(); ++k) mine -= f2[k] * small[k];
  MPI_Allreduce(&mine, &predicted, 1, MPI_DOUBLE, MPI_SUM, comm.raw());
  e.displace_owned(small);
  e.refresh();
  e.evaluate_forces(true);
  const double e2 = e.contact_sums().elastic_normal;
  EXPECT_NEAR((e2 - e1) / predicted, 1.0, 1e-2);
  EXPECT_GT(e1, 0.0);
  EXPECT_NE(e1, e0);
}

// A measurement of the present state (record_without_advancing: an inspecting evaluation) tallies
// the contacts of an evaluation and changes nothing: forces, torques, springs and contact states
// keep their bits, and the tally's sums are those of an ordinary recording evaluation of the state.
TEST(Engine, InspectingEvaluationTalliesWithoutChangingTheState) {
  Comm comm;
  const int n = 6;
  const double a = 1.0, d = 1.98;
  const Box box(Vec3(n * d, n * d, n * d));
  const double tc = contact::normal_timing(kLaw, kRho * sphere_volume(a), kRho * sphere_volume(a)).tc;
  Engine e(comm, config_for(kLaw, tc / 50, 0.2, a), grid(comm, {0, 0, 0}, box.lengths(), 2 * a + 0.2), box, box,
           lattice_rows(comm, box, n, a, d, 0.05), {}, EngineStart::Fresh);
  for (int k = 0; k < 60; ++k) e.step(box.lengths() * (1.0 - 1e-4 * k), false);  // springs loaded
  const std::vector<double> f0 = e.owned_forces();
  auto torques = [&] {
    std::vector<Vec3> t;
    for (Index i = 0; i < e.store().n_owned; ++i) t.push_back(e.store().torque(i));
    return t;
  };
  const std::vector<Vec3> t0 = torques();
  const std::vector<Vec3> xi0 = e.pairs().xi;
  const std::vector<std::uint8_t> state0 = e.pairs().state;
  e.record_without_advancing();
  ASSERT_TRUE(e.tally_current());
  const ContactSums inspected = e.contact_sums();
  EXPECT_EQ(e.owned_forces(), f0);
  EXPECT_EQ(torques(), t0);
  EXPECT_EQ(e.pairs().xi, xi0);
  EXPECT_EQ(e.pairs().state, state0);
  std::int64_t loaded = 0;
  for (const Vec3& x : xi0) loaded += x != Vec3::Zero();
  EXPECT_GT(comm.sum(loaded), 0);  // (a frictional state: there are springs to keep)
  e.evaluate_forces(true);
  const ContactSums recorded = e.contact_sums();
  EXPECT_GT(inspected.contacts, 0);
  EXPECT_EQ(inspected.contacts, recorded.contacts);
  EXPECT_EQ(inspected.elastic_normal, recorded.elastic_normal);
  for (int k = 0; k < 9; ++k) EXPECT_EQ(inspected.virial.data()[k], recorded.virial.data()[k]) << k;
}
