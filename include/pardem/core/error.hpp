#pragma once
// Error types; each maps to a documented process exit status (docs/output-files.md).
#include <stdexcept>
#include <string>

namespace pardem {

enum ExitStatus : int {
  kExitOk = 0,
  kExitRuntime = 1,      // unexpected failure (I/O, MPI, internal check)
  kExitUsage = 2,        // bad command line or job file: nothing was written
  kExitNumerical = 3,    // numerical blow-up detected: diagnosis printed
  kExitCheckpoint = 4,   // unreadable, foreign or corrupt checkpoint / particle file
  kExitFolder = 5,       // output directory locked by another run, or holding another run's outputs
  kExitWrite = 6,        // an output could not be written (disk full, I/O error): previous checkpoint kept
  kExitInterrupted = 75  // stopped by SIGTERM/SIGUSR1 after writing a checkpoint (EX_TEMPFAIL)
};

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what, int status = kExitRuntime) : std::runtime_error(what), status_(status) {}
  int status() const { return status_; }

 private:
  int status_;
};

// A job-file or command-line mistake. The message names the file, line and key.
class JobError : public Error {
 public:
  explicit JobError(const std::string& what) : Error(what, kExitUsage) {}
};

// A numerical blow-up (overlap too large, NaN, particle faster than the skin allows).
class NumericalError : public Error {
 public:
  explicit NumericalError(const std::string& what) : Error(what, kExitNumerical) {}
};

}  // namespace pardem
