#include "pardem/io/timeseries.hpp"

#include <cstdio>
#include <string>

#include "hdf5_util.hpp"
#include "pardem/core/error.hpp"

namespace pardem::io {

namespace {
void check(herr_t e, const std::string& what) {
  if (e < 0) throw Error("HDF5: " + what);
}

void string_attribute(hid_t obj, const std::string& name, const std::string& value) {
  hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, value.empty() ? 1 : value.size());
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t attr = H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
  check(H5Awrite(attr, type, value.empty() ? "" : value.data()), "attribute " + name);
  H5Aclose(attr);
  H5Sclose(space);
  H5Tclose(type);
}

void double_attribute(hid_t obj, const std::string& name, double value) {
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t attr = H5Acreate2(obj, name.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT);
  check(H5Awrite(attr, H5T_NATIVE_DOUBLE, &value), "attribute " + name);
  H5Aclose(attr);
  H5Sclose(space);
}
}  // namespace

TimeSeriesWriter::TimeSeriesWriter(const std::string& path, std::vector<Column> columns, bool append, std::int64_t step)
    : path_(path), columns_(std::move(columns)) {
  if (append && reopen(step)) return;
  file_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file_ < 0) throw Error("cannot create time-series file " + path);
  for (const Column& c : columns_) {
    const int rank = c.width == 1 ? 1 : (c.width == 3 ? 2 : 3);
    hsize_t dims[3] = {0, 3, 3}, maxdims[3] = {H5S_UNLIMITED, 3, 3}, chunk[3] = {256, 3, 3};
    hid_t space = H5Screate_simple(rank, dims, maxdims);
    hid_t plist = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(plist, rank, chunk);
    hid_t type = c.integer ? H5T_NATIVE_INT64 : H5T_NATIVE_DOUBLE;
    hid_t d = H5Dcreate2(file_, c.name.c_str(), type, space, H5P_DEFAULT, plist, H5P_DEFAULT);
    if (d < 0) throw Error("cannot create dataset " + c.name + " in " + path);
    string_attribute(d, "description", c.description);
    dsets_.push_back(d);
    H5Pclose(plist);
    H5Sclose(space);
  }
}

// An existing file of the same columns: cut it after `step` (rows and polar groups a stopped run
// wrote after its last checkpoint) and continue. False if there is no usable file.
bool TimeSeriesWriter::reopen(std::int64_t step) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  FILE* probe = std::fopen(path_.c_str(), "rb");
  if (!probe) return false;
  std::fclose(probe);
  file_ = H5Fopen(path_.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (file_ < 0) throw Error("cannot continue the time series " + path_ + ": not a readable HDF5 file");
  for (const Column& c : columns_) {
    hid_t d = H5Lexists(file_, c.name.c_str(), H5P_DEFAULT) > 0 ? H5Dopen2(file_, c.name.c_str(), H5P_DEFAULT) : -1;
    if (d < 0) throw Error("cannot continue the time series " + path_ + ": dataset '" + c.name + "' is missing");
    dsets_.push_back(d);
  }
  hid_t space = H5Dget_space(dsets_[0]);
  hsize_t n = 0;
  H5Sget_simple_extent_dims(space, &n, nullptr);
  H5Sclose(space);
  std::vector<std::int64_t> steps(n);
  if (n > 0) check(H5Dread(dsets_[0], H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, steps.data()), "read step");
  hsize_t keep = 0;
  while (keep < n && steps[keep] <= step) ++keep;
  for (size_t k = 0; k < columns_.size(); ++k) {
    hsize_t dims[3] = {keep, 3, 3};
    check(H5Dset_extent(dsets_[k], dims), "truncate " + columns_[k].name);
  }
  rows_ = static_cast<std::int64_t>(keep);
  if (H5Lexists(file_, "polar", H5P_DEFAULT) > 0) {
    hid_t g = H5Gopen2(file_, "polar", H5P_DEFAULT);
    H5G_info_t info;
    H5Gget_info(g, &info);
    std::vector<std::string> late;
    for (hsize_t i = 0; i < info.nlinks; ++i) {
      char name[64] = {0};
      H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, name, sizeof name, H5P_DEFAULT);
      hid_t sub = H5Gopen2(g, name, H5P_DEFAULT);
      const double s = h5::read_double_attribute(sub, "step");
      const double tau = h5::read_double_attribute(sub, "tau");
      H5Gclose(sub);
      if (s > static_cast<double>(step)) {
        late.push_back(name);
      } else {
        ++polar_groups_;
        if (s >= last_polar_step_) {
          last_polar_step_ = s;
          last_polar_tau_ = tau;
        }
      }
    }
    for (const std::string& name : late) H5Ldelete(g, name.c_str(), H5P_DEFAULT);
    H5Gclose(g);
  }
  H5Fflush(file_, H5F_SCOPE_GLOBAL);
  return true;
}

TimeSeriesWriter::~TimeSeriesWriter() {
  for (hid_t d : dsets_) H5Dclose(d);
  if (file_ >= 0) H5Fclose(file_);
}

void TimeSeriesWriter::append(const std::vector<double>& values) {
  size_t at = 0;
  for (size_t k = 0; k < columns_.size(); ++k) {
    const Column& c = columns_[k];
    const int rank = c.width == 1 ? 1 : (c.width == 3 ? 2 : 3);
    hsize_t newdims[3] = {static_cast<hsize_t>(rows_ + 1), 3, 3};
    check(H5Dset_extent(dsets_[k], newdims), "extend " + c.name);
    hid_t fspace = H5Dget_space(dsets_[k]);
    hsize_t start[3] = {static_cast<hsize_t>(rows_), 0, 0}, count[3] = {1, 3, 3};
    H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start, nullptr, count, nullptr);
    hsize_t mdims[3] = {1, 3, 3};
    hid_t mspace = H5Screate_simple(rank, mdims, nullptr);
    if (c.integer) {
      std::vector<std::int64_t> iv(static_cast<size_t>(c.width));
      for (int w = 0; w < c.width; ++w) iv[w] = static_cast<std::int64_t>(values[at + w]);
      check(H5Dwrite(dsets_[k], H5T_NATIVE_INT64, mspace, fspace, H5P_DEFAULT, iv.data()), c.name);
    } else {
      check(H5Dwrite(dsets_[k], H5T_NATIVE_DOUBLE, mspace, fspace, H5P_DEFAULT, &values[at]), c.name);
    }
    at += static_cast<size_t>(c.width);
    H5Sclose(mspace);
    H5Sclose(fspace);
  }
  if (at != values.size()) throw Error("internal: time-series row has the wrong length");
  ++rows_;
  H5Fflush(file_, H5F_SCOPE_GLOBAL);
}

// (A restart into a folder whose series another restart from the same checkpoint began finds the
// header there with no row left before the checkpoint's step: it is written again.)
void TimeSeriesWriter::write_attribute(const std::string& name, const std::string& value) {
  if (H5Aexists(file_, name.c_str()) > 0) H5Adelete(file_, name.c_str());
  string_attribute(file_, name, value);
}

void TimeSeriesWriter::write_attribute(const std::string& name, double value) {
  if (H5Aexists(file_, name.c_str()) > 0) H5Adelete(file_, name.c_str());
  double_attribute(file_, name, value);
}

void TimeSeriesWriter::write_polar(int index, const std::vector<std::pair<std::string, double>>& attributes,
                                   const std::vector<std::pair<std::string, std::vector<double>>>& datasets) {
  if (H5Lexists(file_, "polar", H5P_DEFAULT) <= 0) {
    hid_t g = H5Gcreate2(file_, "polar", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Gclose(g);
  }
  char name[32];
  std::snprintf(name, sizeof name, "polar/%03d", index);
  hid_t g = H5Gcreate2(file_, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (g < 0) throw Error(std::string("cannot create group ") + name);
  for (const auto& [k, v] : attributes) double_attribute(g, k, v);
  for (const auto& [k, v] : datasets) {
    hsize_t n = v.size();
    hid_t space = H5Screate_simple(1, &n, nullptr);
    hid_t d = H5Dcreate2(g, k.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    check(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), k);
    H5Dclose(d);
    H5Sclose(space);
  }
  H5Gclose(g);
  H5Fflush(file_, H5F_SCOPE_GLOBAL);
}

}  // namespace pardem::io
