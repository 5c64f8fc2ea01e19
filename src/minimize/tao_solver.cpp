// TAO's lmvm and bncg on the exact-reduction vectors, with the project's convergence test.
#include "tao_solver.hpp"

#include <petsctao.h>

#include <array>
#include <cstring>

#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/minimize/exact_reductions.hpp"
#include "pardem/minimize/petsc_session.hpp"

namespace pardem::minimize {

namespace {

struct Context {
  Objective* objective;
  const Settings* settings;
  Monitor monitor;
  void* monitor_ctx;
  double particles = 0;  // global particle count
  long evaluations = 0;
  double last_energy = 0, last_scale = 0;  // of the last evaluation
  Vec scratch = nullptr;                   // a gradient for re-evaluations
  Stop stop = Stop::Other;
  double max_force = 0, force_scale = 0;
};

PetscErrorCode energy_and_gradient(Tao, Vec x, PetscReal* f, Vec g, void* p) {
  auto& c = *static_cast<Context*>(p);
  return guarded([&] {
    const PetscScalar* u = nullptr;
    PetscScalar* grad = nullptr;
    check(VecGetArrayRead(x, &u), "VecGetArrayRead");
    check(VecGetArray(g, &grad), "VecGetArray");
    *f = c.objective->evaluate(u, grad);
    check(VecRestoreArray(g, &grad), "VecRestoreArray");
    check(VecRestoreArrayRead(x, &u), "VecRestoreArrayRead");
    ++c.evaluations;
    c.last_energy = *f;
    c.last_scale = c.objective->force_scale();
  });
}

// Converged when max_i |F_i| / <f_n> < force_tolerance (an infinity norm: the worst component).
PetscErrorCode convergence_test(Tao tao, void* p) {
  auto& c = *static_cast<Context*>(p);
  return guarded([&] {
    PetscInt its = 0;
    PetscReal f = 0, gnorm = 0, cnorm = 0, xdiff = 0;
    TaoConvergedReason reason;
    check(TaoGetSolutionStatus(tao, &its, &f, &gnorm, &cnorm, &xdiff, &reason), "TaoGetSolutionStatus");
    Vec g = nullptr;
    check(TaoGetGradient(tao, &g, nullptr, nullptr), "TaoGetGradient");
    check(VecNorm(g, NORM_INFINITY, &c.max_force), "VecNorm");
    // <f_n> is of the last evaluation; after a failed line search the solver may have gone back
    // to an earlier state: evaluate that one again.
    if (std::memcmp(&f, &c.last_energy, sizeof f) != 0) {
      Vec x = nullptr;
      check(TaoGetSolution(tao, &x), "TaoGetSolution");
      PetscReal again = 0;
      check(energy_and_gradient(tao, x, &again, c.scratch, &c), "re-evaluation");
    }
    c.force_scale = c.last_scale;
    const double residual = c.force_scale > 0 ? c.max_force / c.force_scale : 0.0;
    const Settings& s = *c.settings;
    TaoConvergedReason r = TAO_CONTINUE_ITERATING;
    if (f < s.energy_floor * c.particles) {  // (first: a packing without contacts has F = 0 too)
      r = TAO_CONVERGED_USER;
      c.stop = Stop::Unjammed;
    } else if (c.max_force == 0.0 || (c.force_scale > 0 && residual < s.force_tolerance)) {
      r = TAO_CONVERGED_USER;
      c.stop = Stop::Converged;
    } else if (its >= s.max_iterations) {
      r = TAO_DIVERGED_MAXITS;
      c.stop = Stop::MaxIterations;
    } else if (its > 0 && c.objective->wants_new_reference()) {
      r = TAO_CONVERGED_USER;
      c.stop = Stop::NewReference;
    }
    check(TaoSetConvergedReason(tao, r), "TaoSetConvergedReason");
    if (c.monitor) c.monitor(c.monitor_ctx, its, c.evaluations, residual);
  });
}

class TaoHandle {
 public:
  explicit TaoHandle(MPI_Comm comm) { check(TaoCreate(comm, &tao_), "TaoCreate"); }
  ~TaoHandle() { TaoDestroy(&tao_); }
  Tao get() const { return tao_; }

 private:
  Tao tao_ = nullptr;
};

class VecHandle {
 public:
  VecHandle(MPI_Comm comm, PetscInt local) { check(VecCreateMPI(comm, local, PETSC_DETERMINE, &v_), "VecCreateMPI"); }
  ~VecHandle() { VecDestroy(&v_); }
  Vec get() const { return v_; }

 private:
  Vec v_ = nullptr;
};

// The solver's own description (type, line search, LMVM matrix, counts): what -tao_view would
// print, into a file of the output folder the job cannot choose (issue 34).
void write_view(MPI_Comm comm, Tao tao, const std::string& path) {
  PetscViewer viewer = nullptr;
  check(PetscViewerASCIIOpen(comm, path.c_str(), &viewer), ("PetscViewerASCIIOpen " + path).c_str());
  const PetscErrorCode e = TaoView(tao, viewer);
  PetscViewerDestroy(&viewer);
  check(e, "TaoView");
}

}  // namespace

Result solve_tao(const Comm& comm, Objective& objective, const Settings& s, Monitor monitor, void* monitor_ctx) {
  ensure_petsc();
  // TAO 3.18's default diagonal Broyden scaling of the LMVM matrix converges slowly here (spring
  // lattice of the tests: 1447 iterations to 1e-10 against 72 with the scalar scaling); the job's
  // options come after this default and can change it.
  const std::string defaults = s.solver == Solver::Lmvm ? "-tao_lmvm_mat_lmvm_scale_type scalar " : "";
  set_options(defaults + s.petsc_options, s.where + ": petsc_options");
  Context c{&objective, &s, monitor, monitor_ctx};
  const PetscInt local = static_cast<PetscInt>(3 * objective.n_owned());
  VecHandle x(comm.raw(), local);
  install_exact_reductions(x.get());
  check(VecSet(x.get(), 0.0), "VecSet");
  PetscInt global = 0;
  check(VecGetSize(x.get(), &global), "VecGetSize");
  c.particles = static_cast<double>(global / 3);

  VecHandle scratch(comm.raw(), local);
  c.scratch = scratch.get();
  TaoHandle tao(comm.raw());
  check(TaoSetType(tao.get(), s.solver == Solver::Lmvm ? TAOLMVM : TAOBNCG), "TaoSetType");
  check(TaoSetSolution(tao.get(), x.get()), "TaoSetSolution");
  check(TaoSetObjectiveAndGradient(tao.get(), nullptr, energy_and_gradient, &c), "TaoSetObjectiveAndGradient");
  check(TaoSetConvergenceTest(tao.get(), convergence_test, &c), "TaoSetConvergenceTest");
  check(TaoSetMaximumIterations(tao.get(), static_cast<PetscInt>(s.max_iterations)), "TaoSetMaximumIterations");
  check(TaoSetMaximumFunctionEvaluations(tao.get(), PETSC_MAX_INT), "TaoSetMaximumFunctionEvaluations");
  TaoLineSearch ls = nullptr;
  check(TaoGetLineSearch(tao.get(), &ls), "TaoGetLineSearch");
  check(TaoLineSearchSetType(ls, slope_line_search()), "TaoLineSearchSetType");  // -tao_ls_type overrides
  check(TaoSetFromOptions(tao.get()), "TaoSetFromOptions");
  check(TaoSolve(tao.get()), "TaoSolve");
  rethrow_kept_exception();
  if (!s.view_file.empty()) write_view(comm.raw(), tao.get(), s.view_file);

  TaoConvergedReason reason;
  PetscInt its = 0;
  check(TaoGetConvergedReason(tao.get(), &reason), "TaoGetConvergedReason");
  check(TaoGetIterationNumber(tao.get(), &its), "TaoGetIterationNumber");
  Result r;
  r.stop = c.stop;
  if (reason == TAO_DIVERGED_LS_FAILURE)
    r.stop = Stop::LineSearchFailed;
  else if (reason != TAO_CONVERGED_USER && reason != TAO_DIVERGED_MAXITS)
    r.stop = Stop::Other;
  r.detail = TaoConvergedReasons[reason];
  r.iterations = its;
  // Leave the objective at the solution (a line search may have ended on another trial point).
  VecHandle g(comm.raw(), local);
  const PetscScalar* u = nullptr;
  PetscScalar* grad = nullptr;
  Vec solution = nullptr;
  check(TaoGetSolution(tao.get(), &solution), "TaoGetSolution");
  check(VecGetArrayRead(solution, &u), "VecGetArrayRead");
  check(VecGetArray(g.get(), &grad), "VecGetArray");
  r.energy = objective.evaluate(u, grad);
  r.max_force = max_abs(comm, grad, static_cast<std::size_t>(local));
  check(VecRestoreArray(g.get(), &grad), "VecRestoreArray");
  check(VecRestoreArrayRead(solution, &u), "VecRestoreArrayRead");
  r.evaluations = c.evaluations + 1;
  r.force_scale = objective.force_scale();
  for (const std::string& o : unused_options())
    if (comm.root()) log_warn(s.where + ": petsc_options: option " + o + " was not used");
  return r;
}

}  // namespace pardem::minimize
