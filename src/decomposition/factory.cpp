#include "pardem/decomposition/factory.hpp"

#include <algorithm>

#include "pardem/decomposition/metis.hpp"

namespace pardem {

std::unique_ptr<Decomposition> make_decomposition(const DecompositionRequest& request, const Comm& comm) {
  const int rank = comm.rank(), size = comm.size();
  switch (request.kind) {
    case DecompositionKind::Cartesian: {
      std::array<int, 3> dims = request.grid;
      if (dims[0] == 0) dims = CartesianDecomposition::choose_dims(size, request.smallest_box, request.cutoff);
      return std::make_unique<CartesianDecomposition>(rank, dims);
    }
    case DecompositionKind::Metis: {
      const double layer = std::max(request.layer, request.cutoff);
      return MetisDecomposition::uniform(comm, MetisDecomposition::choose_cells(request.smallest_box, layer, size),
                                         request.seed);
    }
  }
  return nullptr;
}

}  // namespace pardem
