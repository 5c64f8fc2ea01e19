#include "pardem/forces/forces.hpp"

#include "pair_loop.hpp"

namespace pardem {

using pair_detail::pair_loop_record;

void compute_forces(ParticleStore& s, PairList& list, const Box& box, const contact::LawParams& law,
                    const BackgroundDamping& bg, double dt, bool kick, KernelChoice kernel, ForceWorkspace& work,
                    std::vector<ContactSample>* samples, ForceReport& report, StressProbe* probe) {
  if (probe) probe->clear();
  if (samples) samples->clear();  // (reserved by the caller: Engine::forces)
  report = ForceReport{};
  const bool rec = samples != nullptr;
  if (law.rolling.on()) {  // (io requires mu > 0 for rolling and torsion resistance)
    rolling_loop(rec, s, list, box, law, bg, dt, kick, work, samples, report, probe);
    return;
  }
  if (law.model == contact::Model::HertzMindlin) {
    hertz_loop(rec, s, list, box, law, bg, dt, kick, kernel, work, samples, report, probe);
    return;
  }
  if (kernel.friction && kernel.damping)
    pair_loop_record(rec, s, list, box, contact::LinearSpringDashpot<true, true>(law, dt), bg, dt, kick, work, samples,
                     report, probe);
  else if (kernel.friction)
    pair_loop_record(rec, s, list, box, contact::LinearSpringDashpot<true, false>(law, dt), bg, dt, kick, work, samples,
                     report, probe);
  else if (kernel.damping)
    pair_loop_record(rec, s, list, box, contact::LinearSpringDashpot<false, true>(law, dt), bg, dt, kick, work, samples,
                     report, probe);
  else
    pair_loop_record(rec, s, list, box, contact::LinearSpringDashpot<false, false>(law, dt), bg, dt, kick, work,
                     samples, report, probe);
}

}  // namespace pardem
