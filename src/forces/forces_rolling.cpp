// The pair loop with rolling and torsion resistance (contact/rolling_torsion.hpp) on either law:
// one variant per law, the general one (friction and dashpots on: a zero dashpot gives the bits
// of the variant without it), chosen by compute_forces.
#include "pair_loop.hpp"
#include "pardem/contact/hertz_mindlin.hpp"
#include "pardem/contact/rolling_torsion.hpp"

namespace pardem {

using pair_detail::pair_loop_record;

void rolling_loop(Recording rec, ParticleStore& s, PairList& list, const Box& box, const contact::LawParams& law,
                  const BackgroundDamping& bg, double dt, bool kick, ForceWorkspace& work, ForceReport& report,
                  StressProbe* probe) {
  using contact::WithRollingTorsion;
  if (law.model == contact::Model::HertzMindlin)
    pair_loop_record(rec, s, list, box, WithRollingTorsion<contact::HertzMindlin<true, true>>(law, dt), bg, dt, kick,
                     work, report, probe);
  else
    pair_loop_record(rec, s, list, box, WithRollingTorsion<contact::LinearSpringDashpot<true, true>>(law, dt), bg,
                     dt, kick, work, report, probe);
}

}  // namespace pardem
