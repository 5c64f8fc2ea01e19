// The minimize phase on a real DEM packing: a frictionless packing above jamming minimised to
// max|F|/<f_n> < 1e-10 (checked from the particles' forces, not from the solver's report), the
// same bits on 1 rank (MPI_COMM_SELF of rank 0) and on all ranks of this test, for TAO lmvm and
// FIRE (TAO bncg to 1e-7); a restart from the checkpoint after it (or before it) continues bit for bit;
// below jamming the energy relaxes to the floor (unjammed).
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <cstring>

#include "../support/scenes.hpp"
#include "pardem/run/phase_kind.hpp"
#include "pardem/minimize/petsc_session.hpp"

using namespace pardem;

namespace {

// Gas, dynamic compression to 0.66 (above jamming for w = 1.5), then the minimisations.
std::string job_text(const std::string& dir, const std::string& phases) {
  std::ostringstream s;
  s << "[job]\nname = \"minimize\"\noutput = \"" << dir << "/out\"\n"
    << "[particles]\ncount = 300\nradius_mean = 1.0\npolydispersity = 1.5\ndensity = 2000.0\nseed = 5\n"
    << test::paper_law(0.0) << "[damping]\ntranslational = 100\nrotational = 20\n"
    << "[time]\ndt_over_tc = 0.02\n[neighbors]\nskin = 0.1\n[output]\nprogress_seconds = 0\n"
    << "[[phase]]\nname = \"gas\"\nkind = \"gas\"\nvolume_fraction = 0.3\nvelocity = 0.1\nduration = 2.0\n"
    << "[[phase]]\nname = \"compress\"\nkind = \"isotropic\"\nvolume_fraction = 0.66\nduration = 10.0\n"
    << phases;
  return s.str();
}

std::string minimize_phase(const std::string& name, const std::string& solver, double vf = 0,
                           double tolerance = 1e-10) {
  std::ostringstream s;
  s << "[[phase]]\nname = \"" << name << "\"\nkind = \"minimize\"\nsolver = \"" << solver
    << "\"\nforce_tolerance = " << tolerance << "\nmigrate_distance = 0.5\n";
  if (vf > 0) s << "volume_fraction = " << vf << "\n";
  return s.str();
}

struct Result {
  std::vector<ParticleState> state;
  GlobalQuantities g;
  std::vector<MinimizeReport> reports;
  std::int64_t steps = 0;
};

Result run(MPI_Comm c, const std::string& path, const RunOptions& options = test::quiet_options()) {
  minimize::ensure_petsc();  // collective on MPI_COMM_WORLD: before a run on MPI_COMM_SELF of rank 0
  Comm comm(c);
  Simulation sim(comm, pardem::load_job(path), options);
  sim.run();
  sim.evaluate_forces(true);  // (the state's forces again, recorded: measure() needs the contacts)
  return {sim.gather_state(), sim.measure(), sim.minimizations(), sim.step_count()};
}

bool bits_equal(const Vec3& a, const Vec3& b) { return std::memcmp(a.data(), b.data(), sizeof(double) * 3) == 0; }

// Field by field (the struct's padding bytes are not part of the state).
void expect_bitwise_equal(const Result& a, const Result& b) {
  ASSERT_EQ(a.state.size(), b.state.size());
  EXPECT_EQ(a.steps, b.steps);
  size_t differ = 0;
  for (size_t k = 0; k < a.state.size(); ++k) {
    const ParticleState &p = a.state[k], &q = b.state[k];
    const bool same = p.id == q.id && std::memcmp(&p.radius, &q.radius, sizeof p.radius) == 0 &&
                      std::memcmp(&p.pos, &q.pos, sizeof p.pos) == 0 && bits_equal(p.v, q.v) && bits_equal(p.w, q.w) &&
                      bits_equal(p.f, q.f) && bits_equal(p.t, q.t);
    if (!same && differ++ == 0)
      ADD_FAILURE() << "particle " << p.id << ": v " << p.v.transpose() << " / " << q.v.transpose() << ", w "
                    << p.w.transpose() << " / " << q.w.transpose() << ", t " << p.t.transpose() << " / "
                    << q.t.transpose();
  }
  EXPECT_EQ(differ, 0u) << "particles whose state differs";
  EXPECT_EQ(0, std::memcmp(a.g.stress.data(), b.g.stress.data(), sizeof(Mat3)));
  EXPECT_EQ(a.g.contacts, b.g.contacts);
  EXPECT_EQ(a.g.e_el_normal, b.g.e_el_normal);
  ASSERT_EQ(a.reports.size(), b.reports.size());
  for (size_t k = 0; k < a.reports.size(); ++k) {
    EXPECT_EQ(a.reports[k].iterations, b.reports[k].iterations) << a.reports[k].phase;
    EXPECT_EQ(a.reports[k].evaluations, b.reports[k].evaluations) << a.reports[k].phase;
    EXPECT_EQ(a.reports[k].energy, b.reports[k].energy) << a.reports[k].phase;
  }
}

void polite_barrier() {
  MPI_Request r;
  MPI_Ibarrier(MPI_COMM_WORLD, &r);
  for (int done = 0; !done; usleep(2000)) MPI_Test(&r, &done, MPI_STATUS_IGNORE);
}

// max over particles and components of |F| / <f_n>, from the gathered forces.
double residual_of(const Result& r) {
  double m = 0;
  for (const ParticleState& p : r.state) m = std::max(m, p.f.cwiseAbs().maxCoeff());
  return m / r.g.mean_fn;
}

void check_solver(const std::string& solver, double tolerance = 1e-10) {
  const std::string dir = test::scratch_dir("minimize-" + solver);
  const std::string path = dir + "/job.toml";
  test::write_file(path, job_text(dir, minimize_phase("min", solver, 0, tolerance)));
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  minimize::ensure_petsc();  // (PETSc's initialisation is collective on MPI_COMM_WORLD)
  Result reference;
  if (rank == 0) reference = run(MPI_COMM_SELF, path);
  polite_barrier();  // (the other ranks sleep meanwhile instead of spinning in the next collective)
  const Result parallel = run(MPI_COMM_WORLD, path);
  if (rank != 0) return;
  ASSERT_EQ(reference.reports.size(), 1u);
  const MinimizeReport& m = reference.reports[0];
  EXPECT_EQ(m.stop, "converged");
  EXPECT_LT(m.residual, tolerance);
  EXPECT_LT(residual_of(reference), tolerance);  // the particles' own forces
  EXPECT_GT(reference.g.pressure, 0.0);          // above jamming: a loaded packing
  EXPECT_GT(reference.g.contacts, 2 * 300);
  EXPECT_EQ(reference.g.e_kin, 0.0);  // at rest
  EXPECT_EQ(reference.g.e_el_normal, m.energy);
  std::printf("%s: %ld iterations, %ld evaluations, %ld solves, residual %.3g, p = %.6g\n", solver.c_str(),
              m.iterations, m.evaluations, m.solves, m.residual, reference.g.pressure);
  expect_bitwise_equal(reference, parallel);
}

}  // namespace

TEST(MinimizePhase, LmvmPackingIsBitwiseIdenticalOnAnyRankCount) { check_solver("lmvm"); }
// (bncg to 1e-7 only: it needs about 3 times lmvm's evaluations, docs/jamming.md)
TEST(MinimizePhase, BncgPackingIsBitwiseIdenticalOnAnyRankCount) { check_solver("bncg", 1e-7); }
TEST(MinimizePhase, FirePackingIsBitwiseIdenticalOnAnyRankCount) { check_solver("fire"); }

// A restart from the checkpoint after the minimisation (and from the one before it, which runs
// the minimisation again) ends in the same state as the uninterrupted run, with the same rows.
TEST(MinimizePhase, RestartAroundItContinuesBitwise) {
  const std::string dir = test::scratch_dir("minimize-restart");
  const std::string path = dir + "/job.toml";
  test::write_file(path, job_text(dir, minimize_phase("min", "lmvm") +
                                           "[[phase]]\nname = \"rest\"\nkind = \"relax\"\nduration = 1.0\n"));
  auto options = [&](const std::string& out, const std::string& restart) {
    RunOptions o;
    o.quiet = true;
    o.output_dir = dir + "/" + out;
    o.restart = restart;
    return o;
  };
  const Result whole = run(MPI_COMM_WORLD, path, options("whole", ""));
  const Result after = run(MPI_COMM_WORLD, path, options("after", dir + "/whole/checkpoint-min.h5"));
  const Result before = run(MPI_COMM_WORLD, path, options("before", dir + "/whole/checkpoint-compress.h5"));
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank != 0) return;
  EXPECT_GT(whole.g.e_kin, 0.0);  // the relax phase moved (dynamics after the minimum)
  after.reports.empty() ? void() : ADD_FAILURE() << "the restart after it minimised again";
  Result a = after, b = before;
  a.reports = whole.reports;  // (only the restart before it ran the minimisation)
  expect_bitwise_equal(whole, a);
  expect_bitwise_equal(whole, b);
}

// Below jamming the packing relaxes: the energy per particle falls below the floor.
TEST(MinimizePhase, BelowJammingTheEnergyVanishes) {
  const std::string dir = test::scratch_dir("minimize-unjammed");
  const std::string path = dir + "/job.toml";
  test::write_file(path, job_text(dir, minimize_phase("open", "fire", 0.55)));
  const Result r = run(MPI_COMM_WORLD, path);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank != 0) return;
  ASSERT_EQ(r.reports.size(), 1u);
  EXPECT_EQ(r.reports[0].stop, "unjammed");
  EXPECT_LT(r.reports[0].energy, 1e-20 * 1e5 * 300);  // floor x kn r_mean^2 x N
  EXPECT_NEAR(r.g.volume_fraction, 0.55, 1e-12);
}
