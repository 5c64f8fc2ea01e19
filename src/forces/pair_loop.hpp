#pragma once
// The pair loop as a template of the contact law (private to forces/): forces.cpp instantiates it
// for the linear law, forces_hertz.cpp for Hertz-Mindlin (a translation unit per law: each compiles
// in parallel, and a new law is one more file).
#include "pair_gather.hpp"
#include "stress_probe.hpp"

namespace pardem::pair_detail {

// The list's springs (tangential xi with friction; rolling and torsion with kRolling): a lane's
// back to the list, cleared when the contact opens, the rolling ones loaded (gather_geometry loads xi).
template <bool Friction, bool Rolling>
struct SpringHistory {
  double* __restrict xi;
  double* __restrict xr;
  double* __restrict xo;
  explicit SpringHistory(PairList& list)
      : xi(components(list.xi)), xr(Rolling ? components(list.xr) : nullptr), xo(Rolling ? list.xo.data() : nullptr) {}
  __attribute__((always_inline)) inline void load_rolling(size_t k, int l, contact::BatchIn& in) const {
    if constexpr (Rolling) {
      for (int a = 0; a < 3; ++a) in.xr[a][l] = xr[3 * k + a];
      in.xo[l] = xo[k];
    }
  }
  __attribute__((always_inline)) inline void store(size_t k, int l, const contact::BatchIn& in) const {
    if constexpr (Friction)
      for (int a = 0; a < 3; ++a) xi[3 * k + a] = in.xi[a][l];
    if constexpr (Rolling) {
      for (int a = 0; a < 3; ++a) xr[3 * k + a] = in.xr[a][l];
      xo[k] = in.xo[l];
    }
  }
  __attribute__((always_inline)) inline void end(size_t k, std::uint8_t* state) const {
    state[k] = 0;
    xi[3 * k] = xi[3 * k + 1] = xi[3 * k + 2] = 0.0;
    if constexpr (Rolling) xr[3 * k] = xr[3 * k + 1] = xr[3 * k + 2] = xo[k] = 0.0;
  }
};

// The stress probe's terms of a batch; a law whose stiffness varies with the overlap
// (Hertz-Mindlin) gives each lane's tangent stiffnesses when the stiffness is asked for.
template <class Law>
__attribute__((always_inline)) inline void probe_lanes(const Law& law, StressProbe& probe, int nb,
                                                       const contact::BatchIn& in, const contact::BatchOut& out,
                                                       const Index* si, Index n_owned) {
  constexpr bool friction = Law::kTangential;
  if constexpr (Law::kStiffnessVaries) {
    if (probe.stiffness) {
      alignas(64) double kn_lane[contact::kBatch], kt_lane[contact::kBatch];
      for (int l = 0; l < nb; ++l) {
        const contact::Stiffness k = law.tangent(in.ai[l], in.aj[l], out.delta[l]);
        kn_lane[l] = k.kn;
        kt_lane[l] = k.kt;
      }
      probe_batch(probe, nb, in, out, si, n_owned, friction, kn_lane, kt_lane);
      return;
    }
  }
  probe_batch(probe, nb, in, out, si, n_owned, friction);
}

// Touching pairs are gathered into a batch (each 4 by transposes of their records), the law runs
// over the batch on SIMD lanes (contact/batch.hpp), and the results are added to the particles in
// list order (lane by lane, a 4-wide addition per vector), so every particle still sums its
// contacts in the canonical order. No vector gather instructions: this CPU's are slower than plain
// loads (measured); the records of each 4 touching pairs are transposed into the batch instead.
// Law: the contact law as a type, chosen by compute_forces (kTangential: springs and torques).
// What an instance does besides the law: kForces (the step loop), kRecord (and each touching pair
// to the sink), kInspect (only the sink, the probe and the report: nothing of the state changes).
enum Mode { kForces, kRecord, kInspect };

// The touching pairs of a recording evaluation, handed to the sink 256 at a time (32 KB).
struct SampleChunk {
  static constexpr int kSize = 256;
  ContactSample c[kSize];
  int n = 0;
  __attribute__((always_inline)) inline void push(SampleSink* sink, const ParticleStore& s, const ContactSample& x) {
    c[n++] = x;
    if (n == kSize) flush(sink, s);
  }
  void flush(SampleSink* sink, const ParticleStore& s) {
    if (n > 0) sink->take(s, c, static_cast<size_t>(n));
    n = 0;
  }
};
struct NoChunk {};

template <class Law, Mode M>
void pair_loop(ParticleStore& s, PairList& list, const Box& box, const Law& law,
               const BackgroundDamping& bg, double dt, bool kick, ForceWorkspace& work,
               SampleSink* sink, ForceReport& report, StressProbe* probe) {
  constexpr bool Friction = Law::kTangential;
  constexpr bool Record = M != kForces, Writes = M != kInspect;
  const Law kernel = law;  // (a local copy: the loop's stores cannot alias its parameters)
  using contact::kBatch;
  const size_t npairs = list.size();
  const Index *__restrict lo = list.lo.data(), *__restrict hi = list.hi.data();
  const PackedParticle<Friction>* __restrict rec = pack_particles<Friction>(s, work.particles<Friction>());
  const SpringHistory<Friction, Law::kRolling> springs(list);
  std::uint8_t* __restrict state = list.state.data();
  const double lx = box.to_length(0), ly = box.to_length(1), lz = box.to_length(2);
  double worst = report.max_overlap_ratio;
  contact::BatchIn in;
  contact::BatchOut out;
  alignas(64) Index si[kBatch], sj[kBatch];
  size_t slot[kBatch];
  int nb = 0;
  bool check_worst = true;
  PackedSums<Friction>* __restrict acc = Writes ? zeroed_sums<Friction>(s, work) : nullptr;
  std::conditional_t<Record, SampleChunk, NoChunk> chunk;
  // Law on the batch's lanes, then the results to the particles in list order, lane by lane (a
  // particle may be in consecutive lanes), each as 4-wide additions (add_lane).
  auto scatter_lane = [&](int l, v4d vf, v4d vti, v4d vtj) __attribute__((always_inline)) {
    const size_t k = slot[l]; const Index i = si[l], j = sj[l];
    if constexpr (Writes) {
      add_lane<Friction>(acc, i, j, vf, vti, vtj);
      springs.store(k, l, in);
      state[k] = kTouching | (out.sliding[l] ? kSliding : 0);
    }
    if (check_worst) track_worst(out.delta[l], std::min(in.ai[l], in.aj[l]), s.gid[i], s.gid[j], worst, report);
    if constexpr (Record) chunk.push(sink, s, lane_sample<Friction>(in, out, l, i, j, list.xi[k]));
  };
  auto flush = [&]() __attribute__((always_inline)) {
    report.touching += nb;
    contact::run_batch(kernel, nb, in, out);
    if (probe) probe_lanes(kernel, *probe, nb, in, out, si, s.n_owned);
    check_worst = contact::may_exceed(worst, nb, in, out);
    int l = 0;
    for (; l + 4 <= nb; l += 4) {
      v4d vf[4], vti[4], vtj[4];
      lane_vectors<Friction>(out, l, vf, vti, vtj);
      for (int q = 0; q < 4; ++q) scatter_lane(l + q, vf[q], vti[q], vtj[q]);
    }
    for (; l < nb; ++l)  // (frictionless: the torque vectors are built and not used)
      scatter_lane(l, lane_vector(out.f, l), lane_vector(out.ti, l), lane_vector(out.tj, l));
    nb = 0;
  };

  for (size_t k = 0; k < npairs; ++k) {
    const size_t i = static_cast<size_t>(lo[k]), j = static_cast<size_t>(hi[k]);
    prefetch_partner<Friction, Writes>(hi, k + kAhead, npairs, rec, acc);
    const PackedParticle<Friction>& pi = rec[i];
    const PackedParticle<Friction>& pj = rec[j];
    const double dx = static_cast<double>(static_cast<std::int64_t>(pi.p[0] - pj.p[0])) * lx;
    const double dy = static_cast<double>(static_cast<std::int64_t>(pi.p[1] - pj.p[1])) * ly;
    const double dz = static_cast<double>(static_cast<std::int64_t>(pi.p[2] - pj.p[2])) * lz;
    const double r2 = (dx * dx + dy * dy) + dz * dz;
    const double R = pi.a + pj.a;
    if (!(r2 < R * R)) {
      if (Writes && state[k]) springs.end(k, state);  // the contact opened: its history ends
      continue;
    }
    slot[nb] = k;
    si[nb] = static_cast<Index>(i);
    sj[nb] = static_cast<Index>(j);
    gather_geometry(nb, k, dx, dy, dz, r2, springs.xi, in);
    springs.load_rolling(k, nb, in);
    if ((++nb & 3) == 0) {  // a group of 4 lanes complete: their particles' records
      gather_group<Friction>(nb - 4, rec, si, sj, in);
      if (nb == kBatch) flush();
    }
  }
  if (nb > 0) {
    for (int l = nb & ~3; l < nb; ++l) gather_lane<Friction>(l, rec[si[l]], rec[sj[l]], in);
    flush();
  }
  if constexpr (Record) chunk.flush(sink, s);
  report.finite = Writes ? copy_out<Friction>(s, acc, bg, kick, dt) : true;
  report.max_overlap_ratio = worst;
}

template <class Law>
void pair_loop_record(Recording rec, ParticleStore& s, PairList& list, const Box& box, const Law& law,
                      const BackgroundDamping& bg, double dt, bool kick, ForceWorkspace& work, ForceReport& report,
                      StressProbe* probe) {
  // The probe is a branch of the one loop: a copy of its own ran cold (servo-cost.md).
  if (rec.sink && rec.inspect)
    pair_loop<Law, kInspect>(s, list, box, law, bg, dt, false, work, rec.sink, report, probe);
  else if (rec.sink)
    pair_loop<Law, kRecord>(s, list, box, law, bg, dt, kick, work, rec.sink, report, probe);
  else
    pair_loop<Law, kForces>(s, list, box, law, bg, dt, kick, work, nullptr, report, probe);
}

}  // namespace pardem::pair_detail

namespace pardem {
// The Hertz-Mindlin variants (forces_hertz.cpp), and either law with rolling and torsion resistance
// (forces_rolling.cpp: friction and dashpots on, zeros where the job has none).
void rolling_loop(Recording rec, ParticleStore& s, PairList& list, const Box& box, const contact::LawParams& law,
                  const BackgroundDamping& bg, double dt, bool kick, ForceWorkspace& work, ForceReport& report,
                  StressProbe* probe);
void hertz_loop(Recording rec, ParticleStore& s, PairList& list, const Box& box, const contact::LawParams& law,
                const BackgroundDamping& bg, double dt, bool kick, KernelChoice kernel, ForceWorkspace& work,
                ForceReport& report, StressProbe* probe);
}  // namespace pardem
