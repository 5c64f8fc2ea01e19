// pardem-mpi JOB [--output DIR] [--set key.path=value ...] [--restart FILE|latest] [--overwrite] [--check]
#include <malloc.h>
#include <mpi.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/io/job.hpp"
#include "pardem/run/phase_kind.hpp"
#include "pardem/run/simulation.hpp"

namespace {

const char* kUsage =
    "usage: pardem-mpi JOB [--output DIR] [--set key.path=value ...] [--restart FILE|latest] [--overwrite]\n"
    "                  [--check]\n"
    "\n"
    "Runs the DEM job described by the TOML file JOB on the ranks of mpirun, e.g.\n"
    "  mpirun -np 2 pardem-mpi jobs/uniaxial.toml\n"
    "\n"
    "options:\n"
    "  --output DIR         write the outputs to DIR instead of the job's [job] output\n"
    "  --set key.path=value override a job key, value in TOML syntax (repeatable), e.g.\n"
    "                       --set contact.mu=0.01 --set phase.load.period=2000\n"
    "                       --set job.name=test --set output.polar_tau=[0,0.5]\n"
    "  --restart FILE       continue the run of JOB from its checkpoint FILE (any rank count);\n"
    "                       the time series in the output directory is continued; 'latest':\n"
    "                       the newest complete checkpoint of the output directory's run\n"
    "  --overwrite          a fresh run may replace the outputs of another run in the output\n"
    "                       directory (they are removed first); without it the run refuses\n"
    "  --check              validate the job, print the derived quantities (N, box, tc, e_n,\n"
    "                       dt, steps per phase, decomposition for this rank count) and exit\n"
    "  --help               this text;  --version  the version\n"
    "\n"
    "exit status: 0 done, 1 runtime error, 2 bad job file or command line (nothing written),\n"
    "3 numerical blow-up (diagnosis printed), 4 unreadable particle/checkpoint file,\n"
    "5 output directory in use by another run (lock) or holding another run's outputs,\n"
    "6 an output could not be written (disk full, I/O error; the previous checkpoint is kept),\n"
    "75 stopped by SIGTERM/SIGUSR1 after writing a checkpoint (continue with --restart).\n"
    "Job keys: docs/job-file.md. Output files: docs/output-files.md.\n";

struct Args {
  std::string job, output, restart;
  std::vector<std::string> sets;
  bool check = false, help = false, version = false, overwrite = false;
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    auto value = [&](const char* opt) -> std::string {
      if (i + 1 >= argc) throw pardem::JobError(std::string("command line: ") + opt + " needs a value");
      return argv[++i];
    };
    if (s == "--help" || s == "-h")
      a.help = true;
    else if (s == "--version")
      a.version = true;
    else if (s == "--check")
      a.check = true;
    else if (s == "--overwrite")
      a.overwrite = true;
    else if (s == "--output")
      a.output = value("--output");
    else if (s == "--set")
      a.sets.push_back(value("--set"));
    else if (s == "--restart")
      a.restart = value("--restart");
    else if (s.rfind("--restart=", 0) == 0)
      a.restart = s.substr(10);
    else if (s.rfind("--set=", 0) == 0)
      a.sets.push_back(s.substr(6));
    else if (s.rfind("--output=", 0) == 0)
      a.output = s.substr(9);
    else if (s.rfind("-", 0) == 0)
      throw pardem::JobError("command line: unknown option '" + s + "' (see --help)");
    else if (a.job.empty())
      a.job = s;
    else
      throw pardem::JobError("command line: more than one job file ('" + a.job + "', '" + s + "')");
  }
  if (!a.help && !a.version && a.job.empty()) throw pardem::JobError("command line: no job file given (see --help)");
  return a;
}

}  // namespace

namespace {
// libsuperlu_dist (loaded with PETSc) turns off glibc's mmap allocation and heap trimming in its
// static initialiser (mallopt(M_MMAP_MAX, 0), mallopt(M_TRIM_THRESHOLD, -1)): every block then
// comes from the brk heap and none is given back, so the resident memory of a run is its
// high-water mark for good, whatever it frees (a 1e7-particle run: 9.5 GB of heap per rank).
// Undone before anything is allocated: blocks of 32 MB and more (the particle arrays above about
// 1.4e6 particles per rank, the contact samples, the history records of a rebuild, the
// checkpoint's copies) are mapped and unmapped, the heap's top is trimmed above 128 MB; the step
// loop's smaller buffers stay on the heap and are reused as before.
void give_freed_memory_back() {
  mallopt(M_MMAP_MAX, 65536);  // (glibc's default)
  mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 128 * 1024 * 1024);
}
}  // namespace

int main(int argc, char** argv) {
  give_freed_memory_back();
  MPI_Init(&argc, &argv);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  pardem::log_set_rank(rank);
  int status = pardem::kExitOk;
  try {
    const Args args = parse(argc, argv);
    if (args.help || args.version) {
      if (rank == 0) std::fputs(args.help ? kUsage : "pardem-mpi " PARDEM_VERSION "\n", stdout);
    } else {
      pardem::Comm comm(MPI_COMM_WORLD);
      pardem::io::Job job = pardem::load_job(args.job, args.sets);
      pardem::RunOptions opt;
      opt.output_dir = args.output;
      opt.restart = args.restart;
      opt.claim_folder = !args.check;
      opt.overwrite = args.overwrite;
      pardem::Simulation sim(comm, std::move(job), opt);
      if (args.check) {
        for (const auto& line : sim.describe()) pardem::log_info(line);
        pardem::log_info("job is valid (--check: nothing run, nothing written)");
      } else {
        sim.run();
      }
    }
  } catch (const pardem::Error& e) {
    // Job, numerical and file errors are raised identically on every rank: rank 0 reports.
    status = e.status();
    if (rank == 0 || status == pardem::kExitRuntime) {
      std::fprintf(stderr, "pardem-mpi: error: %s\n", e.what());
      std::fflush(stderr);
    }
    if (status == pardem::kExitRuntime) MPI_Abort(MPI_COMM_WORLD, status);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pardem-mpi: internal error on rank %d: %s\n", rank, e.what());
    std::fflush(stderr);
    MPI_Abort(MPI_COMM_WORLD, pardem::kExitRuntime);
  }
  MPI_Finalize();
  return status;
}
