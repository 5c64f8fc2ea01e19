#pragma once
// The solvers behind minimize() (module-private).
#include "pardem/minimize/minimizer.hpp"

namespace pardem::minimize {

Result solve_tao(const Comm& comm, Objective& objective, const Settings& s, Monitor monitor, void* monitor_ctx);
// Registers (once) and names the slope-only line search of slope_line_search.cpp.
const char* slope_line_search();
Result solve_fire(const Comm& comm, Objective& objective, const Settings& s, Monitor monitor, void* monitor_ctx);

}  // namespace pardem::minimize
