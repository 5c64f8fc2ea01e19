// The pair loop's Hertz-Mindlin instances (contact/hertz_mindlin.hpp), chosen by compute_forces.
#include "pair_loop.hpp"
#include "pardem/contact/hertz_mindlin.hpp"

namespace pardem {

using pair_detail::pair_loop_record;

void hertz_loop(Recording rec, ParticleStore& s, PairList& list, const Box& box, const contact::LawParams& law,
                const BackgroundDamping& bg, double dt, bool kick, KernelChoice kernel, ForceWorkspace& work,
                ForceReport& report, StressProbe* probe) {
  using contact::HertzMindlin;
  if (kernel.friction && kernel.damping)
    pair_loop_record(rec, s, list, box, HertzMindlin<true, true>(law, dt), bg, dt, kick, work, report, probe);
  else if (kernel.friction)
    pair_loop_record(rec, s, list, box, HertzMindlin<true, false>(law, dt), bg, dt, kick, work, report, probe);
  else if (kernel.damping)
    pair_loop_record(rec, s, list, box, HertzMindlin<false, true>(law, dt), bg, dt, kick, work, report, probe);
  else
    pair_loop_record(rec, s, list, box, HertzMindlin<false, false>(law, dt), bg, dt, kick, work, report, probe);
}

}  // namespace pardem
