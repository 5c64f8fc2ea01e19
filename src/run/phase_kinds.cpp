// The registered phase kinds: a new kind is its file, src/run/kind_<name>.cpp (defining
// <name>_kind()), and its name in this list.
#include <algorithm>

#include "pardem/core/error.hpp"
#include "pardem/run/phase_kind.hpp"

#define PARDEM_PHASE_KINDS(X) X(gas) X(isotropic) X(relax) X(deform) X(minimize) X(triaxial) X(mixed)

namespace pardem {

#define PARDEM_DECLARE_KIND(name) const PhaseKind& name##_kind();
PARDEM_PHASE_KINDS(PARDEM_DECLARE_KIND)
#undef PARDEM_DECLARE_KIND

const std::vector<const PhaseKind*>& phase_kinds() {
#define PARDEM_LIST_KIND(name) &name##_kind(),
  static const std::vector<const PhaseKind*> kinds = {PARDEM_PHASE_KINDS(PARDEM_LIST_KIND)};
#undef PARDEM_LIST_KIND
  return kinds;
}

const io::PhaseKindTable& phase_kind_table() {
  static const io::PhaseKindTable table = [] {
    io::PhaseKindTable t;
    for (const PhaseKind* k : phase_kinds()) t.push_back(&k->info());
    return t;
  }();
  return table;
}

const PhaseKind& phase_kind(const std::string& name) {
  for (const PhaseKind* k : phase_kinds())
    if (k->name() == name) return *k;
  throw Error("internal: no phase kind '" + name + "'");
}

io::Job load_job(const std::string& path, const std::vector<std::string>& overrides) {
  return io::load_job(path, overrides, phase_kind_table());
}

}  // namespace pardem
