#include "pardem/core/timer.hpp"

namespace pardem {

const char* section_name(Section s) {
  switch (s) {
    case Section::Pair:
      return "pair";
    case Section::Neighbors:
      return "neighbors";
    case Section::Halo:
      return "halo";
    case Section::Integrate:
      return "integrate";
    case Section::Analysis:
      return "analysis";
    case Section::IO:
      return "io";
    case Section::Other:
      return "other";
    default:
      return "?";
  }
}

}  // namespace pardem
