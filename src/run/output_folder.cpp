// The guarded output directory of a run: lock file, run id, no silent overwrite, restart latest.
#include "pardem/run/output_folder.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/io/checkpoint.hpp"
#include "pardem/io/input_file.hpp"

namespace pardem {

namespace fs = std::filesystem;

namespace {

// Rank 0's verdict, the same exception on every rank (status 0: none).
void agree(const Comm& comm, int status, std::string message) {
  int n[2] = {status, static_cast<int>(message.size())};
  MPI_Bcast(n, 2, MPI_INT, 0, comm.raw());
  message.resize(static_cast<size_t>(n[1]));
  MPI_Bcast(message.data(), n[1], MPI_CHAR, 0, comm.raw());
  if (n[0] == kExitUsage) throw JobError(message);
  if (n[0] != 0) throw Error(message, n[0]);
}

std::string broadcast(const Comm& comm, std::string s) {
  agree(comm, 0, "");
  int n = static_cast<int>(s.size());
  MPI_Bcast(&n, 1, MPI_INT, 0, comm.raw());
  s.resize(static_cast<size_t>(n));
  MPI_Bcast(s.data(), n, MPI_CHAR, 0, comm.raw());
  return s;
}

std::string host_name() {
  char h[256] = {0};
  gethostname(h, sizeof h - 1);
  return h;
}

std::string slurm_job() {
  const char* j = std::getenv("SLURM_JOB_ID");
  return j ? j : "";
}

std::string new_run_id() {
  std::random_device rd;
  return format("%08x%08x", rd(), rd());
}

// key=value lines of a lock file.
std::string field(const std::string& text, const std::string& key) {
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.rfind(key + "=", 0) == 0) return line.substr(key.size() + 1);
  return "";
}

// Does the lock's holder still run? Only decidable on its own host; a pid that now belongs to
// another program (pid reuse) does not hold it.
bool holder_gone(const std::string& text) {
  if (!slurm_job().empty() && field(text, "slurm_job_id") == slurm_job())
    return true;  // an earlier attempt of this job
  if (field(text, "host") != host_name()) return false;
  const long pid = std::atol(field(text, "pid").c_str());
  if (pid <= 0 || (kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH)) return true;
  // A zombie (killed, not yet reaped: containers whose init does not reap) does not run either.
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (stat && std::getline(stat, line)) {
    const size_t paren = line.rfind(')');
    if (paren != std::string::npos && paren + 2 < line.size() && line[paren + 2] == 'Z') return true;
  }
  std::ifstream comm("/proc/" + std::to_string(pid) + "/comm");
  std::string name;
  return comm && std::getline(comm, name) && name != "pardem-mpi";
}

bool is_output(const std::string& n) {
  auto ends = [&](const char* s) {
    return n.size() >= std::strlen(s) && n.compare(n.size() - std::strlen(s), std::string::npos, s) == 0;
  };
  return n == kRunIdFile || n == "timeseries.h5" || n == "snapshots" || n == "snapshots.xdmf" ||
         (n.rfind("checkpoint-", 0) == 0 && (ends(".h5") || ends(".h5.tmp"))) ||
         (n.rfind("particles-", 0) == 0 && (ends(".csv") || ends(".csv.tmp"))) ||
         (n.rfind("minimize-", 0) == 0 && (ends(".json") || ends(".csv") || ends("-solver.txt")));
}

}  // namespace

std::string recorded_run_id(const Comm& comm, const std::string& dir) {
  std::string id;
  if (comm.root()) {
    std::ifstream in(dir + "/" + kRunIdFile);
    std::getline(in, id);
  }
  return broadcast(comm, id);
}

OutputFolder::OutputFolder(const Comm& comm, std::string dir) : comm_(comm), dir_(std::move(dir)) {
  lock();
  recorded_ = pardem::recorded_run_id(comm_, dir_);
}

void OutputFolder::lock() {
  int status = 0;
  std::string msg;
  if (comm_.root()) {
    std::error_code ec;
    fs::create_directories(dir_, ec);
    const std::string path = dir_ + "/" + kLockFile;
    const std::string mine =
        "host=" + host_name() + "\npid=" + std::to_string(getpid()) + "\nslurm_job_id=" + slurm_job() + "\n";
    for (int attempt = 0; attempt < 2 && !locked_ && status == 0; ++attempt) {
      const int fd = ec ? -1 : open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
      if (fd >= 0) {
        locked_ = write(fd, mine.data(), mine.size()) == static_cast<ssize_t>(mine.size());
        close(fd);
        if (!locked_) status = kExitWrite, msg = "cannot write the lock file " + path;
        continue;
      }
      if (ec || errno != EEXIST) {
        status = kExitWrite;
        msg = "output directory " + dir_ + ": cannot create the lock file " + path + ": " +
              (ec ? ec.message() : std::strerror(errno));
        break;
      }
      std::stringstream held;
      held << std::ifstream(path).rdbuf();
      const std::string text = held.str();
      const std::string who =
          format("host %s, pid %s, Slurm job %s", field(text, "host").c_str(), field(text, "pid").c_str(),
                 field(text, "slurm_job_id").empty() ? "none" : field(text, "slurm_job_id").c_str());
      if (attempt == 0 && holder_gone(text)) {
        log_warn("output directory " + dir_ + ": taking over the lock of a run that no longer runs (" + who + ")");
        std::remove(path.c_str());
        continue;
      }
      status = kExitFolder;
      msg = "output directory " + dir_ + " is in use by another run (" + who + ", lock file " + path +
            "); wait for it to end or choose another --output (if that run is gone, e.g. killed on another host, "
            "remove the lock file)";
    }
  }
  agree(comm_, status, msg);
}

OutputFolder::~OutputFolder() {
  if (comm_.root() && locked_) std::remove((dir_ + "/" + kLockFile).c_str());
}

std::vector<std::string> OutputFolder::outputs() const {
  std::vector<std::string> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir_, ec))
    if (is_output(e.path().filename().string())) found.push_back(e.path().filename().string());
  std::sort(found.begin(), found.end());
  return found;
}

std::string OutputFolder::claim(const std::string& checkpoint, const std::string& checkpoint_run_id, bool overwrite) {
  int status = 0;
  std::string msg, id = checkpoint.empty() ? new_run_id() : checkpoint_run_id;
  if (id.empty()) id = recorded_.empty() ? new_run_id() : recorded_;  // a checkpoint from before run ids
  if (comm_.root()) {
    const std::vector<std::string> found = outputs();
    const bool other = checkpoint.empty() ? !found.empty() : !recorded_.empty() && recorded_ != id;
    if (other && !overwrite) {
      status = kExitFolder;
      std::string list;
      for (size_t k = 0; k < found.size() && k < 4; ++k) list += (k ? ", " : "") + found[k];
      if (found.size() > 4) list += format(", ... (%zu files)", found.size());
      msg = checkpoint.empty()
                ? "output directory " + dir_ + " holds the outputs of another run (" + list +
                      "); continue it with --restart latest, choose another --output, or replace it with --overwrite"
                : "checkpoint " + checkpoint + " belongs to run " + id + ", output directory " + dir_ + " holds run " +
                      recorded_ +
                      ": a restart continues only the run that wrote the checkpoint (choose another --output, or "
                      "--overwrite)";
    } else if (other) {
      std::error_code ec;
      for (const auto& n : found)
        if (!fs::equivalent(dir_ + "/" + n, checkpoint, ec)) fs::remove_all(dir_ + "/" + n, ec);
      log_info(format("--overwrite: removed %zu outputs of run %s from %s", found.size(),
                      recorded_.empty() ? "(no run id)" : recorded_.c_str(), dir_.c_str()));
    }
    if (status == 0) {
      std::ofstream out(dir_ + "/" + kRunIdFile);
      out << id << "\n";
      if (!out) status = kExitWrite, msg = "cannot write " + dir_ + "/" + kRunIdFile;
    }
  }
  agree(comm_, status, msg);
  recorded_ = id;
  return id;
}

void refuse_input_among_outputs(const Comm& comm, const std::string& dir, const std::string& input,
                                const std::string& key) {
  std::string msg;
  if (comm.root()) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string n = e.path().filename().string();
      if (is_output(n) && fs::equivalent(e.path(), input, ec))
        msg = key + ": " + input + " is the output " + n + " of the output folder " + dir +
              ", which this run would replace or remove: copy it elsewhere, or choose another output folder";
    }
  }
  agree(comm, msg.empty() ? 0 : kExitUsage, msg);
}

std::string latest_checkpoint(const Comm& comm, const std::string& dir, const std::string& run_id) {
  std::vector<std::pair<std::int64_t, std::string>> found;  // (step, path)
  int skipped = 0;
  if (comm.root()) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string n = e.path().filename().string();
      if (n.rfind("checkpoint-", 0) != 0 || e.path().extension() != ".h5") continue;  // (never a .tmp)
      io::CheckpointHeader h;
      if (const std::string why = io::input_file_problem(e.path().string()); !why.empty()) {
        log_warn("--restart latest: " + e.path().string() + " " + why + ", skipped");
      } else if (!io::read_checkpoint_header(e.path().string(), h)) {
        log_warn("--restart latest: " + e.path().string() + " is not a readable checkpoint, skipped");
      } else if (!run_id.empty() && !h.run_id.empty() && h.run_id != run_id) {
        ++skipped;
      } else {
        found.emplace_back(h.step, e.path().string());
      }
    }
    std::sort(found.begin(), found.end());  // newest last
  }
  int n = static_cast<int>(found.size());
  MPI_Bcast(&n, 1, MPI_INT, 0, comm.raw());
  for (int k = n - 1; k >= 0; --k) {
    const std::string path = broadcast(comm, comm.root() ? found[static_cast<size_t>(k)].second : "");
    io::RunState st;
    std::vector<ParticleRow> rows;
    std::vector<HistoryRecord> records;
    try {
      io::read_checkpoint(comm, path, st, rows, records);  // every check of a restart
      log_info("--restart latest: " + path + format(" (step %lld)", static_cast<long long>(st.step)));
      return path;
    } catch (const Error& e) {
      if (comm.root())
        log_warn(std::string("--restart latest: ") + e.what() + (k > 0 ? "; trying the previous checkpoint" : ""));
    }
  }
  throw JobError("--restart latest: no complete checkpoint in " + dir +
                 (skipped ? format(" (%d of other runs skipped)", skipped) : "") + "; start the run without --restart");
}

}  // namespace pardem
