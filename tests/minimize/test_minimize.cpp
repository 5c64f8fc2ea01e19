// The minimisers on a spring lattice with a known minimum, split over the ranks of this test:
// each solver converges to max|F| / <f| < 1e-10 at the analytic energy, the minimised state is
// bitwise the one found on a single rank (MPI_COMM_SELF of rank 0), and every reduction PETSc
// logged went through the exact operations.
#include <gtest/gtest.h>
#include <petsclog.h>

#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "pardem/minimize/exact_reductions.hpp"
#include "pardem/minimize/petsc_session.hpp"
#include "spring_lattice.hpp"

using namespace pardem;
using test::SpringLattice;

namespace {

constexpr int kSide = 6;
constexpr double kDisorder = 0.3;

struct Outcome {
  minimize::Result result;
  std::vector<double> positions;
};

Outcome solve(MPI_Comm c, minimize::Solver solver, const std::string& options = "", const std::string& view = "") {
  Comm comm(c);
  SpringLattice lattice(comm, kSide, kDisorder);
  minimize::Settings s;
  s.solver = solver;
  s.force_tolerance = 1e-10;
  s.max_iterations = 20000;
  s.petsc_options = options;
  s.view_file = view;
  Outcome o{minimize::minimize(comm, lattice, s), lattice.last_positions()};
  return o;
}

void expect_analytic_minimum(const Outcome& o) {
  const minimize::Result& r = o.result;
  EXPECT_EQ(r.stop, minimize::Stop::Converged) << minimize::stop_name(r.stop) << " " << r.detail;
  EXPECT_LT(r.residual(), 1e-10) << r.detail << " iterations " << r.iterations << " max|F| " << r.max_force;
  const double n = kSide * kSide * kSide;
  const double stretch = SpringLattice::a - SpringLattice::l0;
  const double e_min = 3 * n * SpringLattice::k * stretch * stretch / 2;
  EXPECT_NEAR(r.energy, e_min, 1e-12 * e_min);
  EXPECT_NEAR(r.force_scale, SpringLattice::k * stretch, 1e-10);
  // Straight, uniform chains: every node is its x-neighbour's position minus (a, 0, 0).
  Comm self(MPI_COMM_SELF);
  SpringLattice geometry(self, kSide, kDisorder);
  double worst = 0;
  for (long i = 0; i < geometry.total(); ++i)
    for (int axis = 0; axis < 3; ++axis) {
      double d[3];
      geometry.bond(o.positions, i, geometry.neighbour(i, axis, 1), d);
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::fabs(d[c] - (c == axis ? 1.0 : 0.0)));
    }
  EXPECT_LT(worst, 1e-9) << "largest deviation of a bond from the perfect lattice";
}

void check_solver(minimize::Solver solver) {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  Outcome single;
  if (rank == 0) single = solve(MPI_COMM_SELF, solver);
  const Outcome all = solve(MPI_COMM_WORLD, solver);
  expect_analytic_minimum(all);
  if (rank != 0) return;
  std::printf("%s: %ld iterations, %ld evaluations, max|F|/<f> = %.3g\n", minimize::solver_name(solver),
              all.result.iterations, all.result.evaluations, all.result.residual());
  expect_analytic_minimum(single);
  EXPECT_EQ(single.result.iterations, all.result.iterations);
  EXPECT_EQ(single.result.evaluations, all.result.evaluations);
  EXPECT_EQ(0, std::memcmp(&single.result.energy, &all.result.energy, sizeof(double)));
  ASSERT_EQ(single.positions.size(), all.positions.size());
  EXPECT_EQ(0, std::memcmp(single.positions.data(), all.positions.data(), single.positions.size() * sizeof(double)))
      << "the minimised lattice differs between 1 rank and this rank count";
}

}  // namespace

TEST(Minimize, LmvmReachesTheAnalyticMinimumBitwiseOnAnyRankCount) { check_solver(minimize::Solver::Lmvm); }
TEST(Minimize, BncgReachesTheAnalyticMinimumBitwiseOnAnyRankCount) { check_solver(minimize::Solver::Bncg); }
TEST(Minimize, FireReachesTheAnalyticMinimumBitwiseOnAnyRankCount) { check_solver(minimize::Solver::Fire); }

// PETSc's event log counts every call of a vector reduction; each must have run our exact
// operation (a vector created without them, or a reduction we did not replace, would show here).
TEST(Minimize, EveryReductionTheTaoSolversCallIsExact) {
  minimize::ensure_petsc();
  ASSERT_EQ(0, PetscLogDefaultBegin());
  struct Pair {
    const char* event;
    minimize::ExactOp op;
  };
  const Pair pairs[] = {{"VecDot", minimize::ExactOp::Dot},   {"VecTDot", minimize::ExactOp::TDot},
                        {"VecMDot", minimize::ExactOp::MDot}, {"VecMTDot", minimize::ExactOp::MTDot},
                        {"VecNorm", minimize::ExactOp::Norm}, {"VecDotNorm2", minimize::ExactOp::DotNorm2}};
  auto logged = [](const char* name) {
    PetscLogEvent e;
    PetscLogEventGetId(name, &e);
    PetscEventPerfInfo info;
    PetscLogEventGetPerfInfo(PETSC_DETERMINE, e, &info);
    return static_cast<long>(info.count);
  };
  std::vector<long> before;
  for (const Pair& p : pairs) before.push_back(logged(p.event));
  minimize::reset_exact_op_counts();
  solve(MPI_COMM_WORLD, minimize::Solver::Lmvm);
  solve(MPI_COMM_WORLD, minimize::Solver::Bncg);
  const minimize::ExactOpCounts counts = minimize::exact_op_counts();
  long total = 0;
  for (std::size_t k = 0; k < std::size(pairs); ++k) {
    const long ours = counts[static_cast<std::size_t>(pairs[k].op)];
    EXPECT_EQ(logged(pairs[k].event) - before[k], ours) << pairs[k].event;
    total += ours;
  }
  EXPECT_GT(counts[static_cast<std::size_t>(minimize::ExactOp::Dot)], 100);
  EXPECT_GT(total, 200);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank == 0)
    for (std::size_t k = 0; k < counts.size(); ++k)
      std::printf("exact %-14s %ld calls\n", minimize::exact_op_name(static_cast<minimize::ExactOp>(k)), counts[k]);
}

// The job's PETSc options reach TAO, and an option nothing reads is reported.
TEST(Minimize, PetscOptionsComeFromTheJobAndUnusedOnesAreReported) {
  const Outcome other = solve(MPI_COMM_WORLD, minimize::Solver::Bncg, "-tao_bncg_type prp -no_such_option 3");
  const std::vector<std::string> unused = minimize::unused_options();
  EXPECT_NE(std::find(unused.begin(), unused.end(), "-no_such_option"), unused.end());
  EXPECT_EQ(std::find(unused.begin(), unused.end(), "-tao_bncg_type"), unused.end());
  const Outcome standard = solve(MPI_COMM_WORLD, minimize::Solver::Bncg);
  EXPECT_NE(other.result.iterations, standard.result.iterations) << "the option had no effect";
  EXPECT_TRUE(minimize::unused_options().empty());
}

// The database holds what set_options was given and nothing else: PetscInitialize read no
// command line, PETSC_OPTIONS or .petscrc (the app test app_job_paths sets those for the real
// binary and checks that nothing of them arrives).
TEST(Minimize, TheOptionsDatabaseHoldsTheGivenOptionsOnly) {
  minimize::ensure_petsc();
  auto all = [] {
    char* text = nullptr;
    EXPECT_EQ(0, PetscOptionsGetAll(nullptr, &text));
    const std::string s = text ? text : "";
    PetscFree(text);
    return s;
  };
  minimize::set_options("-tao_ls_type unit   -tao_bncg_type prp", "test");
  EXPECT_EQ(all(), "-tao_bncg_type prp -tao_ls_type unit ");  // (PETSc lists them sorted)
  minimize::set_options("", "test");
  EXPECT_EQ(all(), "");
}

// solver_view: the solver's TaoView goes to the file the run names; the solve keeps its bits.
TEST(Minimize, SolverViewWritesTheTaoViewAndChangesNothing) {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  long pid = static_cast<long>(getpid());
  MPI_Bcast(&pid, 1, MPI_LONG, 0, MPI_COMM_WORLD);
  const std::string view = ::testing::TempDir() + "/pardem-solver-view-" + std::to_string(pid) + ".txt";
  const Outcome plain = solve(MPI_COMM_WORLD, minimize::Solver::Bncg);
  const Outcome viewed = solve(MPI_COMM_WORLD, minimize::Solver::Bncg, "", view);
  EXPECT_EQ(plain.result.iterations, viewed.result.iterations);
  EXPECT_EQ(0, std::memcmp(plain.positions.data(), viewed.positions.data(), plain.positions.size() * sizeof(double)));
  MPI_Barrier(MPI_COMM_WORLD);
  if (rank == 0) {
    std::ifstream in(view);
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_NE(text.str().find("type: bncg"), std::string::npos) << text.str();
    EXPECT_NE(text.str().find("TaoLineSearch Object"), std::string::npos) << text.str();
    std::remove(view.c_str());
  }
}
