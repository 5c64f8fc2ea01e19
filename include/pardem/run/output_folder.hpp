#pragma once
// The output directory of a run, guarded (docs/output-files.md, "Output folders"): a lock file
// names the run that holds it (host, pid, Slurm job id), a run id ties the folder's outputs and
// checkpoints to the run that wrote them, and a fresh run does not overwrite another run's
// outputs unless asked (--overwrite).
#include <memory>
#include <string>
#include <vector>

#include "pardem/parallel/comm.hpp"

namespace pardem {

constexpr const char* kLockFile = "pardem.lock";
constexpr const char* kRunIdFile = "run-id";

class OutputFolder {
 public:
  // Collective. Creates `dir` and takes its lock, or throws Error(kExitFolder) naming the
  // holder. A lock left by a process that no longer runs on this host (or by an earlier
  // incarnation of this Slurm job) is taken over with a message.
  OutputFolder(const Comm& comm, std::string dir);
  ~OutputFolder();  // releases the lock (rank 0)
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  // The run id recorded in the folder ("" if none).
  const std::string& recorded_run_id() const { return recorded_; }
  // Collective: decides which run the folder holds from now on and returns its id. A fresh run
  // (`checkpoint` empty) refuses a folder with another run's outputs unless `overwrite`, which
  // removes them; a restart continues the run of its checkpoint (`checkpoint_run_id`, "" for a
  // checkpoint older than run ids) and refuses a folder of another run unless `overwrite`.
  std::string claim(const std::string& checkpoint, const std::string& checkpoint_run_id, bool overwrite);

 private:
  void lock();
  std::vector<std::string> outputs() const;  // rank 0: the run outputs present (names)

  const Comm& comm_;
  std::string dir_;
  std::string recorded_;
  bool locked_ = false;
};

// Collective: the run id recorded in `dir` ("" if none; nothing is created).
std::string recorded_run_id(const Comm& comm, const std::string& dir);

// Collective: refuses (JobError naming `key`, e.g. "job.toml:5: particles.start_from") when
// `input`, a file the run reads, is one of the run outputs of `dir`: a fresh run would remove it
// (--overwrite) or write over it. A run never writes what it reads (issue 34).
void refuse_input_among_outputs(const Comm& comm, const std::string& dir, const std::string& input,
                                const std::string& key);

// Collective. `--restart latest`: the newest checkpoint in `dir` (by step; `.tmp` files are never
// candidates) of the run `run_id` (any run if empty) that passes its checks; a failing one is
// reported and the next older one tried. Throws JobError if there is none.
std::string latest_checkpoint(const Comm& comm, const std::string& dir, const std::string& run_id);

}  // namespace pardem
