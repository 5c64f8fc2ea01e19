#include "pardem/minimize/minimizer.hpp"

#include <stdexcept>

#include "tao_solver.hpp"

namespace pardem::minimize {

Solver solver_from_name(const std::string& name) {
  if (name == "lmvm") return Solver::Lmvm;
  if (name == "bncg") return Solver::Bncg;
  if (name == "fire") return Solver::Fire;
  throw std::invalid_argument("unknown solver \"" + name + "\" (lmvm, bncg or fire)");
}

const char* solver_name(Solver s) {
  switch (s) {
    case Solver::Lmvm:
      return "lmvm";
    case Solver::Bncg:
      return "bncg";
    case Solver::Fire:
      return "fire";
  }
  return "?";
}

const char* stop_name(Stop s) {
  switch (s) {
    case Stop::Converged:
      return "converged";
    case Stop::Unjammed:
      return "unjammed";
    case Stop::MaxIterations:
      return "max_iterations";
    case Stop::LineSearchFailed:
      return "line_search_failed";
    case Stop::NewReference:
      return "new_reference";
    case Stop::Other:
      return "other";
  }
  return "?";
}

Result minimize(const Comm& comm, Objective& objective, const Settings& settings, Monitor monitor, void* monitor_ctx) {
  if (settings.solver == Solver::Fire) return solve_fire(comm, objective, settings, monitor, monitor_ctx);
  return solve_tao(comm, objective, settings, monitor, monitor_ctx);
}

}  // namespace pardem::minimize
