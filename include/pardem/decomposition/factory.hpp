#pragma once
// The one place where a Decomposition is created, keyed by its kind. A new decomposition (a
// METIS partition) is a new class in its own file and one more case here.
#include <array>
#include <memory>

#include "pardem/core/types.hpp"
#include "pardem/decomposition/decomposition.hpp"

namespace pardem {

enum class DecompositionKind {
  Cartesian,  // job file: kind = "grid"
  Metis       // kind = "metis"
};

struct DecompositionRequest {
  DecompositionKind kind = DecompositionKind::Cartesian;
  std::array<int, 3> grid{0, 0, 0};  // Cartesian: ranks per axis; all 0 = choose
  Vec3 smallest_box = Vec3::Ones();  // the smallest box lengths the run will reach (per axis)
  double cutoff = 0.0;               // the neighbor cutoff 2 r_max + skin
  double layer = 0.0;                // Metis: the widest ghost layer of the run (0: the cutoff)
  int seed = 1;                      // Metis: METIS's random seed (fixed: the same partition every run)
};

// Collective (Metis partitions on rank 0 and broadcasts). Throws Error if no region layout fits
// the request.
std::unique_ptr<Decomposition> make_decomposition(const DecompositionRequest& request, const Comm& comm);

}  // namespace pardem
