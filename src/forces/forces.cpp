#include "pardem/forces/forces.hpp"

#include "pair_loop.hpp"

namespace pardem {

using pair_detail::pair_loop_record;

void compute_forces(ParticleStore& s, PairList& list, const Box& box, const contact::LawParams& law,
                    const BackgroundDamping& bg, double dt, bool kick, KernelChoice kernel, ForceWorkspace& work,
                    Recording rec, ForceReport& report, StressProbe* probe) {
  if (probe) probe->clear();
  report = ForceReport{};
  if (law.rolling.on()) {  // (io requires mu > 0 for rolling and torsion resistance)
    rolling_loop(rec, s, list, box, law, bg, dt, kick, work, report, probe);
    return;
  }
  if (law.model == contact::Model::HertzMindlin) {
    hertz_loop(rec, s, list, box, law, bg, dt, kick, kernel, work, report, probe);
    return;
  }
  if (kernel.friction && kernel.damping)
    pair_loop_record(rec, s, list, box, contact::LinearSpringDashpot<true, true>(law, dt), bg, dt, kick, work, report,
                     probe);
  else if (kernel.friction)
    pair_loop_record(rec, s, list, box, contact::LinearSpringDashpot<true, false>(law, dt), bg, dt, kick, work, report,
                     probe);
  else if (kernel.damping)
    pair_loop_record(rec, s, list, box, contact::LinearSpringDashpot<false, true>(law, dt), bg, dt, kick, work, report,
                     probe);
  else
    pair_loop_record(rec, s, list, box, contact::LinearSpringDashpot<false, false>(law, dt), bg, dt, kick, work, report,
                     probe);
}

}  // namespace pardem
