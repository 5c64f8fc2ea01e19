#pragma once
// The stress probe's terms of one batch of the force loop (forces.hpp StressProbe). Private to
// forces/ (forces.cpp calls it, stress_probe.cpp has it).
#include "pardem/contact/batch.hpp"
#include "pardem/forces/forces.hpp"

namespace pardem {

// Lanes [0, nb) of a batch; lanes whose lower member (si) is a ghost are the owner's to count.
// Out of line: the pair loop keeps its registers, and a probe runs on few steps (the servo's
// readings). kn_lane, kt_lane: each lane's tangent stiffnesses, for a law whose stiffness depends on
// the overlap (Hertz-Mindlin); null: the probe's constant kn and kt (the linear law).
void probe_batch(StressProbe& probe, int nb, const contact::BatchIn& in, const contact::BatchOut& out,
                 const Index* si, Index n_owned, bool friction, const double* kn_lane = nullptr,
                 const double* kt_lane = nullptr);

}  // namespace pardem
