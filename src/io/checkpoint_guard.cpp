// Checkpoint writes that fail cleanly: the free-space check before a write, the message and
// clean-up after a failed one, and the header read that orders a folder's checkpoints.
#include "checkpoint_guard.hpp"

#include <sys/statvfs.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>

#include "hdf5_util.hpp"
#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"

namespace pardem::io {

using h5::Handle;

namespace {

const char* errno_name(int e) {
  switch (e) {
    case ENOSPC:
      return "ENOSPC, no space left on device";
    case EDQUOT:
      return "EDQUOT, disk quota exceeded";
    case EIO:
      return "EIO, input/output error";
    case EROFS:
      return "EROFS, read-only file system";
    case EACCES:
      return "EACCES, permission denied";
    default:
      return nullptr;
  }
}

}  // namespace

// Free bytes for an unprivileged writer in the directory of `path` (-1 if unknown).
double free_bytes(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  struct statvfs fs;
  if (statvfs(dir.c_str(), &fs) != 0) return -1;
  return static_cast<double>(fs.f_bavail) * static_cast<double>(fs.f_frsize);
}

// Rank 0 decides whether the estimated file fits (test hook PARDEM_TEST_NO_SPACE_CHECK=1 skips
// this, to exercise the failure of a real write).
void check_space(const Comm& comm, const std::string& path, double need) {
  double avail = -1;
  if (comm.root() && !std::getenv("PARDEM_TEST_NO_SPACE_CHECK")) avail = free_bytes(path);
  MPI_Bcast(&avail, 1, MPI_DOUBLE, 0, comm.raw());
  if (avail >= 0 && avail < need)
    throw Error(format("checkpoint %s: not enough space (ENOSPC): the file needs about %.1f MB, the file system has "
                       "%.1f MB free; nothing was written, the previous checkpoint is kept",
                       path.c_str(), need / 1e6, avail / 1e6),
                kExitWrite);
}

// After a failed write: every rank has the same `what`; the reason the OS gave, if any rank has
// one, and the free space say whether the disk is full.
[[noreturn]] void write_failed(const Comm& comm, const std::string& path, const std::string& tmp,
                               const std::string& what, int err) {
  const int code = static_cast<int>(comm.max(static_cast<std::int64_t>(errno_name(err) ? err : 0)));
  std::string msg = "checkpoint " + path + ": " + what;
  if (code != 0) msg += std::string(" (") + errno_name(code) + ")";
  if (comm.root()) {
    std::remove(tmp.c_str());
    const double avail = free_bytes(path);
    if (code == 0 && avail >= 0 && avail < 1e6) msg += format(" (the file system is full: %.0f kB free)", avail / 1e3);
  }
  comm.barrier();
  throw Error(msg + "; " + tmp + " removed, the previous checkpoint is kept", kExitWrite);
}

bool read_checkpoint_header(const std::string& path, CheckpointHeader& header) {
  if (!is_hdf5_file(path)) return false;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.valid()) return false;
  try {
    if (!h5::has_attribute(file.get(), "format") ||
        h5::read_string_attribute(file.get(), "format") != kCheckpointFormat ||
        H5Lexists(file.get(), "state", H5P_DEFAULT) <= 0)
      return false;
    header.run_id = h5::has_attribute(file.get(), "run_id") ? h5::read_string_attribute(file.get(), "run_id") : "";
    Handle g(H5Gopen2(file.get(), "state", H5P_DEFAULT), H5Gclose);
    header.step = h5::read_int_attribute(g.get(), "step");
  } catch (const std::runtime_error&) {
    return false;
  }
  return true;
}

}  // namespace pardem::io
