#pragma once
// Small helpers over the HDF5 C API for the parallel files (checkpoints, snapshots): RAII handles,
// attributes, and collective writes/reads of row blocks.
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

#include "pardem/core/fixed_point.hpp"
#include "pardem/parallel/comm.hpp"

namespace pardem::io::h5 {

// Owns an HDF5 identifier and closes it with the right function.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer c) : id_(id), close_(c) {}
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    reset();
    id_ = o.id_;
    close_ = o.close_;
    o.id_ = -1;
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { reset(); }
  void reset() {
    if (id_ >= 0 && close_) close_(id_);
    id_ = -1;
  }
  // Closes now and returns the status (a file's close flushes its metadata: it can fail).
  herr_t close() {
    const herr_t e = id_ >= 0 && close_ ? close_(id_) : 0;
    id_ = -1;
    return e;
  }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_ = -1;
  Closer close_ = nullptr;
};

// A file opened by every rank with the MPI-IO driver (collective metadata).
Handle create_parallel(const Comm& comm, const std::string& path);
Handle open_parallel(const Comm& comm, const std::string& path);  // invalid handle on failure
Handle create_group(hid_t parent, const char* name);

void write_attribute(hid_t obj, const char* name, const std::string& value);
void write_attribute(hid_t obj, const char* name, double value);
void write_attribute(hid_t obj, const char* name, std::int64_t value);
void write_attribute(hid_t obj, const char* name, const double* values, int n);
void write_attribute_u64(hid_t obj, const char* name, const std::uint64_t* values, int n);
bool has_attribute(hid_t obj, const char* name);
// Readers throw std::runtime_error("attribute <name> ...") when missing or of the wrong kind.
std::string read_string_attribute(hid_t obj, const char* name);
double read_double_attribute(hid_t obj, const char* name);
std::int64_t read_int_attribute(hid_t obj, const char* name);
void read_attribute(hid_t obj, const char* name, double* values, int n);
void read_attribute_u64(hid_t obj, const char* name, std::uint64_t* values, int n);

// The innermost message of the current HDF5 error stack ("" if none): what failed, in HDF5's
// words (e.g. the MPI-IO error of a full disk), without printing the stack.
std::string error_text();

// A dataset of `total` rows of `width` elements written in slabs (the rounds of a checkpoint):
// created at its full size with its attributes (the checksum to come, the description), which
// lays the file out as a write in one call does; each write() adds its rows' share of the
// checksum, finish() stores the sum. Collective, every call on every rank.
class RowsDataset {
 public:
  RowsDataset(hid_t parent, const char* name, hid_t type, size_t elem_size, std::int64_t total, int width,
              const char* description);
  // This rank's rows [offset, offset + count) (the ranks' slabs of one call do not overlap).
  void write(const Comm& comm, std::int64_t offset, std::int64_t count, const void* data);
  // The same, by this rank alone (independent I/O: no rank waits for another, as a collective
  // write of each column of each round of a checkpoint would, ~5 s a round on a loaded machine):
  // "" or why it failed. The caller agrees on failures (comm.any) before any rank throws.
  std::string write_own(std::int64_t offset, std::int64_t count, const void* data);
  const std::string& name() const { return name_; }
  // The dataset's checksum (the same on every rank), stored as its attribute.
  std::uint64_t finish(const Comm& comm);

 private:
  Handle d_;
  std::string name_;
  hid_t type_;
  size_t row_bytes_;
  std::int64_t total_;
  int width_;
  std::uint64_t sum_ = 0;  // this rank's rows' share
};

// Collective, after write_own of each column (why[c]: its result): throws, on every rank, naming
// the first column that failed on some rank (with this rank's reason, if it failed there too).
void agree_written(const Comm& comm, const std::vector<RowsDataset>& columns, const std::vector<std::string>& why);

// Collective write of a dataset of `total` rows of `width` elements, this rank's rows starting at
// `offset`, in one slab. Returns the dataset's checksum (the same on every rank), stored as its
// attribute.
std::uint64_t write_rows(const Comm& comm, hid_t parent, const char* name, hid_t type, size_t elem_size,
                         std::int64_t total, int width, std::int64_t offset, std::int64_t count, const void* data,
                         const char* description);
// Collective read of rows [offset, offset + count); checks the shape (total, width) and the
// checksum; throws std::runtime_error with the reason.
void read_rows(const Comm& comm, hid_t parent, const char* name, hid_t type, size_t elem_size, std::int64_t total,
               int width, std::int64_t offset, std::int64_t count, void* data);

}  // namespace pardem::io::h5
