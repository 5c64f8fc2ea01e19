#pragma once
// The rules between the contact law's keys (src/io/job_contact.cpp), called by job.cpp's
// check_combinations. Private to io/.
#include "job_context.hpp"
#include "pardem/io/phase_kind.hpp"

namespace pardem::io {

// Each model's keys required, the other model's refused; Hertz-Mindlin's density from particles;
// a minimize phase refused with Hertz-Mindlin.
void check_contact_model(Context& c, Job& job, const PhaseKindTable& kinds);

// Rolling and torsion resistance: each spring with its limit, dashpots with their springs, mu > 0.
void check_rolling(Context& c, const Job& job);

}  // namespace pardem::io
