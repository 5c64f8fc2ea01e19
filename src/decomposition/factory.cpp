#include "pardem/decomposition/factory.hpp"

namespace pardem {

std::unique_ptr<Decomposition> make_decomposition(const DecompositionRequest& request, int rank, int size) {
  switch (request.kind) {
    case DecompositionKind::Cartesian: {
      std::array<int, 3> dims = request.grid;
      if (dims[0] == 0) dims = CartesianDecomposition::choose_dims(size, request.smallest_box, request.cutoff);
      return std::make_unique<CartesianDecomposition>(rank, dims);
    }
  }
  return nullptr;
}

}  // namespace pardem
