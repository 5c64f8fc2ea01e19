#pragma once
// Files a run reads (the job file, particles.start_from, --restart): regular files only, opened
// without blocking and read in bounded lines. A device, a pipe or a directory would stall the run
// or feed it without end (/dev/zero, a FIFO nobody writes), and a file without line ends would
// grow a line buffer until the node runs out of memory (issue 34; docs/job-file.md, "Files a job
// names").
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace pardem::io {

// Why `path` cannot be read as an input file: "" if it is a regular file (its size then goes to
// *size), else "no such file", "is a directory", "is a named pipe (FIFO)", "is a character
// device", ... (stat only: opening a FIFO would block).
std::string input_file_problem(const std::string& path, std::int64_t* size = nullptr);

// Opens a regular file for reading (O_NONBLOCK, so that a FIFO put there after a check cannot
// block; cleared once fstat says it is a regular file). Returns the descriptor, or -1 with the
// reason in `why` (as input_file_problem, or strerror); the file's size goes to *size.
int open_input(const std::string& path, std::string& why, std::int64_t* size = nullptr);

// A text file read line by line through a fixed buffer. A line longer than kMaxLine bytes, or a
// control byte other than tab, CR, FF and VT, is no text of the expected format: refused with
// Error(kExitCheckpoint) "<path>:<line>: ... not <what>".
class LineReader {
 public:
  static constexpr std::size_t kMaxLine = 65536;
  // Throws Error(kExitCheckpoint) "<path>: cannot open particle file[: why]".
  LineReader(const std::string& path, const char* what);
  // Reads from byte `from` on (a line start), numbering the lines from lines_before + 1 (a rank's
  // byte range of a particle file, parallel_read.hpp).
  LineReader(const std::string& path, const char* what, std::int64_t from, std::int64_t lines_before);
  ~LineReader();
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

  // The next line without its '\n'; false at the end of the file.
  bool next(std::string& line);
  std::int64_t number() const { return number_; }       // of the last line returned (1-based)
  std::int64_t size() const { return size_; }           // of the file, when it was opened
  std::int64_t offset() const { return at_ + begin_; }  // of the next line's first byte

 private:
  [[noreturn]] void fail(const std::string& what) const;
  bool fill();

  std::string path_;
  const char* what_;
  std::FILE* file_ = nullptr;
  std::vector<char> buffer_;
  std::size_t begin_ = 0, end_ = 0;
  std::int64_t number_ = 0;
  std::int64_t size_ = 0;
  std::int64_t at_ = 0;  // the file offset of buffer_[0]
};

}  // namespace pardem::io
