#include "pardem/io/input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"

namespace pardem::io {

namespace {

// "" for a regular file, else what it is instead (the reason every caller prints).
std::string kind_problem(mode_t mode) {
  if (S_ISREG(mode)) return "";
  const char* what = S_ISDIR(mode)    ? "is a directory"
                     : S_ISFIFO(mode) ? "is a named pipe (FIFO)"
                     : S_ISCHR(mode)  ? "is a character device"
                     : S_ISBLK(mode)  ? "is a block device"
                     : S_ISSOCK(mode) ? "is a socket"
                                      : nullptr;
  return what ? std::string(what) + ", not a regular file" : "is not a regular file";
}

}  // namespace

std::string input_file_problem(const std::string& path, std::int64_t* size) {
  struct stat st;
  if (stat(path.c_str(), &st) != 0) return errno == ENOENT || errno == ENOTDIR ? "no such file" : std::strerror(errno);
  const std::string why = kind_problem(st.st_mode);
  if (why.empty() && size) *size = static_cast<std::int64_t>(st.st_size);
  return why;
}

int open_input(const std::string& path, std::string& why, std::int64_t* size) {
  const int fd = open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    why = errno == ENOENT ? "no such file" : std::strerror(errno);
    return -1;
  }
  struct stat st;
  why = fstat(fd, &st) != 0 ? std::strerror(errno) : kind_problem(st.st_mode);
  if (size) *size = static_cast<std::int64_t>(st.st_size);
  if (why.empty() && fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) & ~O_NONBLOCK) == 0) return fd;
  if (why.empty()) why = std::strerror(errno);
  close(fd);
  return -1;
}

LineReader::LineReader(const std::string& path, const char* what) : path_(path), what_(what), buffer_(kMaxLine) {
  std::string why;
  const int fd = open_input(path, why, &size_);
  if (fd >= 0) file_ = fdopen(fd, "rb");
  if (!file_) {
    if (fd >= 0) close(fd);
    throw Error(path + ": cannot open particle file" + (why.empty() || why == "no such file" ? "" : ": " + why),
                kExitCheckpoint);
  }
}

LineReader::LineReader(const std::string& path, const char* what, std::int64_t from, std::int64_t lines_before)
    : LineReader(path, what) {
  if (from > 0 && fseeko(file_, static_cast<off_t>(from), SEEK_SET) != 0)
    throw Error(path + ": cannot seek in the particle file: " + std::strerror(errno), kExitCheckpoint);
  at_ = from;
  number_ = lines_before;
}

LineReader::~LineReader() {
  if (file_) std::fclose(file_);
}

void LineReader::fail(const std::string& what) const {
  throw Error(format("%s:%lld: %s", path_.c_str(), static_cast<long long>(number_), what.c_str()), kExitCheckpoint);
}

bool LineReader::fill() {
  at_ += static_cast<std::int64_t>(end_);
  begin_ = 0;
  end_ = std::fread(buffer_.data(), 1, buffer_.size(), file_);
  if (end_ == 0 && std::ferror(file_)) fail(std::string("cannot read the file: ") + std::strerror(errno));
  return end_ > 0;
}

bool LineReader::next(std::string& line) {
  line.clear();
  bool any = false;
  for (;;) {
    if (begin_ == end_ && !fill()) break;
    any = true;
    const char* from = buffer_.data() + begin_;
    const void* nl = std::memchr(from, '\n', end_ - begin_);
    const std::size_t n = nl ? static_cast<const char*>(nl) - from : end_ - begin_;
    // (Checked as the bytes come: a file of zeros is refused at its first block.)
    for (std::size_t k = 0; k < n; ++k) {
      const unsigned char c = static_cast<unsigned char>(from[k]);
      if (c < 0x20 && c != '\t' && c != '\r' && c != '\f' && c != '\v') {
        ++number_;
        fail(std::string("binary content: not ") + what_);
      }
    }
    if (line.size() + n > kMaxLine) {
      ++number_;
      fail(format("a line longer than %zu bytes: not %s", kMaxLine, what_));
    }
    line.append(from, n);
    begin_ += n + (nl ? 1 : 0);
    if (nl) break;
  }
  if (any) ++number_;
  return any;
}

}  // namespace pardem::io
