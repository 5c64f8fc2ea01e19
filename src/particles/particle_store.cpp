#include "pardem/particles/particle_store.hpp"

namespace pardem {

void ParticleStore::permute_owned(const std::vector<Index>& order) {
  visit([&](auto& field, unsigned) {
    // The field's capacity kept: the ghosts added next fit it (a smaller block, then a regrowth,
    // left a freed block in the heap at every rebuild: resident memory the run no longer used).
    std::remove_reference_t<decltype(field)> out;
    out.reserve(field.capacity());
    out.resize(order.size());
    for (size_t k = 0; k < order.size(); ++k) out[k] = field[order[k]];
    field.swap(out);
  });
  n_owned = static_cast<Index>(order.size());
}

}  // namespace pardem
