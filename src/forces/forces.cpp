#include "pardem/forces/forces.hpp"

#include <cmath>

namespace pardem {

namespace {

template <bool Friction, bool Damping, bool Record>
void pair_loop(ParticleStore& s, PairList& list, const Box& box, const contact::LawParams& law,
               double dt, std::vector<ContactSample>* samples, ForceReport& report) {
  const size_t npairs = list.size();
  const Index* lo = list.lo.data();
  const Index* hi = list.hi.data();
  double worst = report.max_overlap_ratio;
  std::int64_t touching = 0;
  for (size_t k = 0; k < npairs; ++k) {
    const Index i = lo[k], j = hi[k];
    const Vec3 d = box.separation(s.pos[i], s.pos[j]);
    const double r2 = d.squaredNorm();
    const double R = s.radius[i] + s.radius[j];
    if (!(r2 < R * R)) {
      if (list.state[k]) {  // the contact opened: its history ends
        list.state[k] = 0;
        list.xi[k] = Vec3::Zero();
      }
      continue;
    }
    ++touching;
    const double r = std::sqrt(r2);
    const contact::PairVelocities u{s.vp[i], s.vp[j], s.wp[i], s.wp[j],
                                    s.vh[i], s.vh[j], s.wh[i], s.wh[j]};
    contact::ContactForce c;
    contact::contact_force<Friction, Damping>(law, dt, d, r, s.radius[i], s.radius[j], u,
                                              list.xi[k], c);
    s.f[i] = s.f[i] + c.force;
    s.f[j] = s.f[j] - c.force;
    if constexpr (Friction) {
      s.t[i] = s.t[i] + c.torque_i;
      s.t[j] = s.t[j] + c.torque_j;
    }
    list.state[k] = kTouching | (c.sliding ? kSliding : 0);
    const double amin = std::min(s.radius[i], s.radius[j]);
    if (!(c.delta <= worst * amin)) {  // a new largest overlap ratio (also catches NaN)
      const double ratio = c.delta / amin;
      worst = std::isnan(ratio) ? INFINITY : ratio;
      report.worst_a = s.gid[i];
      report.worst_b = s.gid[j];
      report.worst_delta = c.delta;
    }
    if constexpr (Record) {
      samples->push_back({i, j, d, c.n, c.ft, list.xi[k], c.fn, c.delta, c.sliding});
    }
  }
  report.max_overlap_ratio = worst;
  report.touching = touching;
}

template <bool Friction, bool Damping>
void pair_loop_record(bool record, ParticleStore& s, PairList& list, const Box& box,
                      const contact::LawParams& law, double dt, std::vector<ContactSample>* samples,
                      ForceReport& report) {
  if (record) pair_loop<Friction, Damping, true>(s, list, box, law, dt, samples, report);
  else pair_loop<Friction, Damping, false>(s, list, box, law, dt, samples, report);
}

}  // namespace

void compute_forces(ParticleStore& s, PairList& list, const Box& box, const contact::LawParams& law,
                    const BackgroundDamping& bg, double dt, KernelChoice kernel,
                    std::vector<ContactSample>* samples, ForceReport& report) {
  const Index n = s.size();
  for (Index i = 0; i < n; ++i) s.f[i] = Vec3::Zero();
  if (kernel.friction)
    for (Index i = 0; i < n; ++i) s.t[i] = Vec3::Zero();
  if (samples) samples->clear();
  report = ForceReport{};
  const bool rec = samples != nullptr;
  if (kernel.friction && kernel.damping) pair_loop_record<true, true>(rec, s, list, box, law, dt, samples, report);
  else if (kernel.friction) pair_loop_record<true, false>(rec, s, list, box, law, dt, samples, report);
  else if (kernel.damping) pair_loop_record<false, true>(rec, s, list, box, law, dt, samples, report);
  else pair_loop_record<false, false>(rec, s, list, box, law, dt, samples, report);

  // Background damping after the contacts, so each particle's sum keeps its canonical order.
  if (bg.translational > 0.0)
    for (Index i = 0; i < s.n_owned; ++i) s.f[i] = s.f[i] - bg.translational * s.vp[i];
  if (kernel.friction && bg.rotational > 0.0)
    for (Index i = 0; i < s.n_owned; ++i) s.t[i] = s.t[i] - bg.rotational * s.wp[i];
}

}  // namespace pardem
