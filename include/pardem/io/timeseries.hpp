#pragma once
// The time-series file: one HDF5 dataset per quantity, one row per output step, written by rank 0
// and flushed after every row (a killed run leaves a readable file). Columns are declared once;
// tensors are stored as (n, 3, 3), vectors as (n, 3), scalars as (n,). h5py and pandas read it
// directly (docs/output-files.md). Polar distributions go to groups /polar/<k>.
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

namespace pardem::io {

struct Column {
  std::string name;
  int width;     // 1, 3 or 9
  bool integer;  // int64 instead of double
  std::string description;
};

class TimeSeriesWriter {
 public:
  // Creates (truncates) the file on rank 0 of the job; other ranks never construct one. With
  // `append` and an existing file (a restart), keeps its rows and polar groups up to `step` and
  // continues after them.
  TimeSeriesWriter(const std::string& path, std::vector<Column> columns, bool append = false, std::int64_t step = 0);
  ~TimeSeriesWriter();
  TimeSeriesWriter(const TimeSeriesWriter&) = delete;
  TimeSeriesWriter& operator=(const TimeSeriesWriter&) = delete;

  // values: the columns' numbers concatenated in declaration order (integers as doubles).
  void append(const std::vector<double>& values);
  void write_attribute(const std::string& name, const std::string& value);
  void write_attribute(const std::string& name, double value);
  // A group /polar/<index> with attributes and equal-length 1-D datasets.
  void write_polar(int index, const std::vector<std::pair<std::string, double>>& attributes,
                   const std::vector<std::pair<std::string, std::vector<double>>>& datasets);
  const std::string& path() const { return path_; }
  std::int64_t rows() const { return rows_; }
  int polar_groups() const { return polar_groups_; }
  // Of the polar groups kept on reopening: the step and tau of the latest (step -1 if none).
  // A group at the restart step itself was measured after the checkpoint was written (the state
  // at a phase start) and must not be measured again.
  double last_polar_step() const { return last_polar_step_; }
  double last_polar_tau() const { return last_polar_tau_; }

 private:
  std::string path_;
  std::vector<Column> columns_;
  hid_t file_ = -1;
  std::vector<hid_t> dsets_;
  std::int64_t rows_ = 0;
  int polar_groups_ = 0;
  double last_polar_step_ = -1, last_polar_tau_ = 0;
  bool reopen(std::int64_t step);
};

}  // namespace pardem::io
