#include "pardem/particles/particle_store.hpp"

namespace pardem {

void ParticleStore::permute_owned(const std::vector<Index>& order) {
  visit([&](auto& field, unsigned) {
    std::remove_reference_t<decltype(field)> out(order.size());
    for (size_t k = 0; k < order.size(); ++k) out[k] = field[order[k]];
    field.swap(out);
  });
  n_owned = static_cast<Index>(order.size());
}

}  // namespace pardem
