#pragma once
// The initial state of a run: a random gas, a particle file (CSV, LAMMPS data) or a checkpoint
// (a restart, or a branch from it), as rows spread over the ranks (the Engine sends them to
// their owners).
#include <string>
#include <vector>

#include "pardem/io/checkpoint.hpp"
#include "pardem/io/job.hpp"
#include "pardem/parallel/comm.hpp"
#include "pardem/run/plan.hpp"

namespace pardem {

struct InitialState {
  std::vector<ParticleRow> rows;       // this rank's share
  std::vector<HistoryRecord> records;  // contacts (from a checkpoint)
  Vec3 box = Vec3::Ones(), box_ref = Vec3::Ones();
  io::CheckpointIO read;  // the checkpoint's reading time and size
};

// Collective. `restart`: a checkpoint to continue (--restart), else the job's start. Sets the
// run's progress (and step and time, on a restart) from a checkpoint. Throws JobError.
InitialState initial_state(const Comm& comm, const io::Job& job, const std::string& restart, RunProgress& progress,
                           std::int64_t& step, double& time);

ParticleTotals particle_totals(const Comm& comm, const std::vector<ParticleRow>& rows);

}  // namespace pardem
