#pragma once
// Energy minimisation of one rank's share of the degrees of freedom, against a callback.
// The unknowns are displacements u (n_owned x 3 per rank, row-major) from the positions the
// objective had when the solve began; ownership is frozen during a solve. Every reduction is
// exact (exact_reductions.hpp), so the minimised state is the same bits on any rank count, as
// long as the objective's energy and gradient are.
#include <cstddef>
#include <string>

#include "pardem/parallel/comm.hpp"

namespace pardem::minimize {

class Objective {
 public:
  virtual ~Objective() = default;
  // Owned particles on this rank (the vector holds 3 numbers per particle).
  virtual std::size_t n_owned() const = 0;
  // Moves the owned particles to reference + u and returns the total energy (every rank gets
  // the same value); writes dE/du of the owned particles to gradient (n_owned x 3).
  virtual double evaluate(const double* u, double* gradient) = 0;
  // The force scale of the last evaluated state: mean normal contact force <f_n> (0: no contacts).
  virtual double force_scale() const = 0;
  // An upper bound of the Hessian's largest eigenvalue (per unit mass): FIRE's time step.
  virtual double stiffness_bound() const = 0;
  // True when the solve should stop and start again from the present state (the DEM adapter:
  // particles have moved too far from where ownership was frozen). Called after each iteration,
  // on every rank; must return the same on every rank.
  virtual bool wants_new_reference() const { return false; }
};

enum class Solver { Lmvm, Bncg, Fire };
Solver solver_from_name(const std::string& name);  // throws std::invalid_argument
const char* solver_name(Solver s);

struct Settings {
  Solver solver = Solver::Fire;
  double force_tolerance = 1e-10;  // on max_i |F_i| / <f_n> (infinity norm over components)
  long max_iterations = 100000;
  // Below jamming the energy relaxes to zero and <f_n> with it: the state counts as force-free
  // (converged, `unjammed`) when the energy per particle falls below this (objective units).
  double energy_floor = 0.0;
  std::string petsc_options;       // TAO solvers: extra PETSc options (from the job file)
  std::string view_file;           // TAO solvers: write TaoView of each solve here ("": none)
  std::string where = "minimize";  // names the job-file phase in messages
};

enum class Stop { Converged, Unjammed, MaxIterations, LineSearchFailed, NewReference, Other };
const char* stop_name(Stop s);

struct Result {
  Stop stop = Stop::Other;
  long iterations = 0;
  long evaluations = 0;  // energy + gradient evaluations
  double energy = 0.0;
  double max_force = 0.0;    // max_i |F_i| at the end
  double force_scale = 0.0;  // <f_n> at the end
  double residual() const { return force_scale > 0 ? max_force / force_scale : 0.0; }
  std::string detail;  // TAO's converged reason, when there is one
};

// Observer for convergence histories (benchmarks): called after each iteration.
using Monitor = void (*)(void* ctx, long iteration, long evaluations, double residual);

// Minimises; on return the objective has last been evaluated at the final state.
Result minimize(const Comm& comm, Objective& objective, const Settings& settings, Monitor monitor = nullptr,
                void* monitor_ctx = nullptr);

}  // namespace pardem::minimize
