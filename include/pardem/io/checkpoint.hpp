#pragma once
// Checkpoints: the complete state of a run in one parallel HDF5 file (docs/checkpoints.md).
// Rows are sorted by particle id (contacts by their id pair), so the file does not depend on the
// rank count that wrote it, and any rank count can read it. Every dataset carries a checksum;
// the file is written under a temporary name and renamed when complete.
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "pardem/core/fixed_point.hpp"
#include "pardem/core/types.hpp"
#include "pardem/parallel/comm.hpp"
#include "pardem/particles/history_record.hpp"
#include "pardem/particles/particle_row.hpp"
#include "pardem/particles/row_source.hpp"

namespace pardem::io {

constexpr std::int64_t kCheckpointVersion = 1;
constexpr const char* kCheckpointFormat = "pardem-mpi checkpoint";

using pardem::ParticleRow;  // (particles/particle_row.hpp)
using pardem::RowSource;    // (particles/row_source.hpp)

// Where the run stands.
struct RunState {
  std::int64_t step = 0;
  double time = 0;
  std::int64_t phase = 0;       // index of the phase to continue (== number of phases: done)
  std::int64_t phase_step = 0;  // steps of that phase already done
  std::string phase_name;       // its name ("" when done)
  double tau = NAN;             // tau of the element test at this step (NaN outside deform phases)
  Vec3 box = Vec3::Ones(), box_ref = Vec3::Ones(), phase_box = Vec3::Ones();
  Vec3 strain_reference = Vec3::Ones();
  bool has_strain_reference = false;  // an element test has started (tau = 0 was passed)
  std::array<std::uint64_t, 4> rng{};
  std::int64_t steps_done = 0, polar_index = 0;
  double last_polar_tau = NAN, max_inertial = 0, dt = 0;
  std::string job_text, job_overrides, job_file;  // the job file, and the --set overrides run with it
  std::string run_id;                             // the run that wrote it ("" before run ids)
  std::int64_t particles = 0, contacts = 0;       // totals in the file
  std::vector<double> driver_state;               // the box driver's own (a stress servo's), mid-phase
};

struct CheckpointIO {
  double seconds = 0;
  std::int64_t bytes = 0;
};

// Collective. Before writing, rank 0 compares the estimated size with the free space of the
// file system (a collective HDF5 write that runs out of space on one rank only can hang);
// errors (disk full, I/O) throw Error(kExitWrite) naming the file and the reason, on every
// rank, after the temporary file is removed: the previous checkpoint is untouched.
// `source`: this rank's particles (ids 0..N-1 over all ranks) and contacts (each once over all
// ranks, a < b), taken from it in rounds of a window of ids (P x 2^16; the environment's
// PARDEM_TEST_CHECKPOINT_WINDOW=K: K, for tests), each round sent to the ranks that write it and
// freed: what a checkpoint holds beside the run is one window, not a copy of every row (a run's
// peak memory). The file does not depend on the window.
CheckpointIO write_checkpoint(const Comm& comm, const std::string& path, RunState state, RowSource& source);

// Collective. Validates format, version, datasets, shapes and checksums (Error with status
// kExitCheckpoint naming the file and the problem); each rank gets a contiguous block of the
// rows (sorted by id) and of the records (sorted by id pair).
CheckpointIO read_checkpoint(const Comm& comm, const std::string& path, RunState& state, std::vector<ParticleRow>& rows,
                             std::vector<HistoryRecord>& records);

// What rank 0 needs to order the checkpoints of a folder without reading them (serial, no
// checksums): false if the file cannot be opened as a pardem-mpi checkpoint.
struct CheckpointHeader {
  std::int64_t step = 0;
  std::string run_id;
};
bool read_checkpoint_header(const std::string& path, CheckpointHeader& header);

// Free bytes for an unprivileged writer in the file system of `path`'s directory (-1 if unknown).
double free_bytes(const std::string& path);

// True if the file begins with the HDF5 signature.
bool is_hdf5_file(const std::string& path);

}  // namespace pardem::io
