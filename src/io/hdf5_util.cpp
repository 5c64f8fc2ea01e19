#include "hdf5_util.hpp"

#include <cstring>
#include <stdexcept>

namespace pardem::io::h5 {

namespace {

constexpr size_t kMaxStringAttribute = 64 << 20;

void check(herr_t e, const std::string& what) {
  if (e < 0) throw std::runtime_error(what);
}

// An FNV-1a-style hash over the row index and the row's bytes, 8 bytes at a time: summed over
// rows (mod 2^64) it does not depend on which rank holds which rows, and it changes if a row is
// altered or moved.
std::uint64_t row_hash(std::uint64_t row, const unsigned char* p, size_t n) {
  constexpr std::uint64_t prime = 1099511628211ULL;
  std::uint64_t h = (1469598103934665603ULL ^ row) * prime;
  size_t k = 0;
  for (; k + 8 <= n; k += 8) {
    std::uint64_t w;
    std::memcpy(&w, p + k, 8);
    h = (h ^ w) * prime;
    h ^= h >> 29;
  }
  for (; k < n; ++k) h = (h ^ p[k]) * prime;
  return h;
}

std::uint64_t local_checksum(std::int64_t offset, std::int64_t count, size_t row_bytes, const void* data) {
  std::uint64_t sum = 0;
  const unsigned char* p = static_cast<const unsigned char*>(data);
  for (std::int64_t r = 0; r < count; ++r)
    sum += row_hash(static_cast<std::uint64_t>(offset + r), p + static_cast<size_t>(r) * row_bytes, row_bytes);
  return sum;
}

std::uint64_t checksum(const Comm& comm, std::int64_t offset, std::int64_t count, size_t row_bytes, const void* data) {
  std::uint64_t sum = local_checksum(offset, count, row_bytes, data);
  MPI_Allreduce(MPI_IN_PLACE, &sum, 1, MPI_UINT64_T, MPI_SUM, comm.raw());
  return sum;
}

Handle fapl(const Comm& comm) {
  Handle p(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  H5Pset_fapl_mpio(p.get(), comm.raw(), MPI_INFO_NULL);
  H5Pset_all_coll_metadata_ops(p.get(), true);
  H5Pset_coll_metadata_write(p.get(), true);
  return p;
}

Handle collective() {
  Handle x(H5Pcreate(H5P_DATASET_XFER), H5Pclose);
  H5Pset_dxpl_mpio(x.get(), H5FD_MPIO_COLLECTIVE);
  return x;
}

void write_attr(hid_t obj, const char* name, hid_t type, hid_t space, const void* v) {
  Handle a(H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!a.valid()) throw std::runtime_error(std::string("cannot create attribute ") + name);
  check(H5Awrite(a.get(), type, v), std::string("cannot write attribute ") + name);
}

Handle open_attr(hid_t obj, const char* name) {
  if (H5Aexists(obj, name) <= 0) throw std::runtime_error(std::string("attribute '") + name + "' is missing");
  return Handle(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
}

void read_numeric(hid_t obj, const char* name, hid_t type, void* out, int n) {
  Handle a = open_attr(obj, name);
  Handle s(H5Aget_space(a.get()), H5Sclose);
  if (H5Sget_simple_extent_npoints(s.get()) != n)
    throw std::runtime_error(std::string("attribute '") + name + "' has the wrong size");
  check(H5Aread(a.get(), type, out), std::string("cannot read attribute ") + name);
}

herr_t innermost(unsigned, const H5E_error2_t* e, void* out) {
  if (e->desc && *e->desc) *static_cast<std::string*>(out) = e->desc;
  return 0;
}

}  // namespace

std::string error_text() {
  std::string s;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, innermost, &s);
  return s;
}

Handle create_parallel(const Comm& comm, const std::string& path) {
  Handle p = fapl(comm);
  Handle f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, p.get()), H5Fclose);
  if (!f.valid()) throw std::runtime_error("cannot create " + path);
  return f;
}

Handle open_parallel(const Comm& comm, const std::string& path) {
  Handle p = fapl(comm);
  return Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, p.get()), H5Fclose);
}

Handle create_group(hid_t parent, const char* name) {
  Handle g(H5Gcreate2(parent, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  if (!g.valid()) throw std::runtime_error(std::string("cannot create group ") + name);
  return g;
}

void write_attribute(hid_t obj, const char* name, const std::string& value) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), value.empty() ? 1 : value.size());
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  write_attr(obj, name, type.get(), space.get(), value.empty() ? "" : value.data());
}

void write_attribute(hid_t obj, const char* name, double value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  write_attr(obj, name, H5T_NATIVE_DOUBLE, space.get(), &value);
}

void write_attribute(hid_t obj, const char* name, std::int64_t value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  write_attr(obj, name, H5T_NATIVE_INT64, space.get(), &value);
}

void write_attribute(hid_t obj, const char* name, const double* values, int n) {
  hsize_t dims = static_cast<hsize_t>(n);
  Handle space(H5Screate_simple(1, &dims, nullptr), H5Sclose);
  write_attr(obj, name, H5T_NATIVE_DOUBLE, space.get(), values);
}

void write_attribute_u64(hid_t obj, const char* name, const std::uint64_t* values, int n) {
  hsize_t dims = static_cast<hsize_t>(n);
  Handle space(H5Screate_simple(1, &dims, nullptr), H5Sclose);
  write_attr(obj, name, H5T_NATIVE_UINT64, space.get(), values);
}

bool has_attribute(hid_t obj, const char* name) { return H5Aexists(obj, name) > 0; }

std::string read_string_attribute(hid_t obj, const char* name) {
  Handle a = open_attr(obj, name);
  Handle type(H5Aget_type(a.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING)
    throw std::runtime_error(std::string("attribute '") + name + "' is not a string");
  if (H5Tis_variable_str(type.get()) > 0)
    throw std::runtime_error(std::string("attribute '") + name + "' is a variable-length string");
  // (A damaged size must not allocate without bound: what we write is the job text, a few kB.)
  const size_t n = H5Tget_size(type.get());
  if (n > kMaxStringAttribute)
    throw std::runtime_error(std::string("attribute '") + name + "' claims " + std::to_string(n) + " bytes");
  std::string s(n, '\0');
  check(H5Aread(a.get(), type.get(), s.data()), std::string("cannot read attribute ") + name);
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

double read_double_attribute(hid_t obj, const char* name) {
  double v = 0;
  read_numeric(obj, name, H5T_NATIVE_DOUBLE, &v, 1);
  return v;
}

std::int64_t read_int_attribute(hid_t obj, const char* name) {
  std::int64_t v = 0;
  read_numeric(obj, name, H5T_NATIVE_INT64, &v, 1);
  return v;
}

void read_attribute(hid_t obj, const char* name, double* values, int n) {
  read_numeric(obj, name, H5T_NATIVE_DOUBLE, values, n);
}

void read_attribute_u64(hid_t obj, const char* name, std::uint64_t* values, int n) {
  read_numeric(obj, name, H5T_NATIVE_UINT64, values, n);
}

RowsDataset::RowsDataset(hid_t parent, const char* name, hid_t type, size_t elem_size, std::int64_t total, int width,
                         const char* description)
    : name_(name), type_(type), row_bytes_(elem_size * static_cast<size_t>(width)), total_(total), width_(width) {
  hsize_t dims[2] = {static_cast<hsize_t>(total), static_cast<hsize_t>(width)};
  Handle fspace(H5Screate_simple(width == 1 ? 1 : 2, dims, nullptr), H5Sclose);
  d_ = Handle(H5Dcreate2(parent, name, type, fspace.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
  if (!d_.valid()) throw std::runtime_error(std::string("cannot create dataset ") + name);
  // (Parallel HDF5 allocates a dataset's space when it is created: the data written later does not
  // move what these attributes allocate.)
  const std::uint64_t none = 0;
  write_attribute_u64(d_.get(), "checksum", &none, 1);
  write_attribute(d_.get(), "description", std::string(description));
}

void RowsDataset::write(const Comm& comm, std::int64_t offset, std::int64_t count, const void* data) {
  const int rank = width_ == 1 ? 1 : 2;
  Handle fspace(H5Dget_space(d_.get()), H5Sclose);
  hsize_t start[2] = {static_cast<hsize_t>(offset), 0},
          cnt[2] = {static_cast<hsize_t>(count), static_cast<hsize_t>(width_)};
  Handle mspace(H5Screate_simple(rank, cnt, nullptr), H5Sclose);
  if (count > 0) {
    H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start, nullptr, cnt, nullptr);
  } else {
    H5Sselect_none(fspace.get());
    H5Sselect_none(mspace.get());
  }
  Handle x = collective();
  // (HDF5 cannot transfer to a zero-size dataset; the same on every rank.) A full disk may fail
  // the write on one rank only: agree before anyone throws (or the others would hang).
  const bool failed = total_ > 0 && H5Dwrite(d_.get(), type_, mspace.get(), fspace.get(), x.get(), data) < 0;
  const std::string why = failed ? error_text() : "";
  if (comm.any(failed))
    throw std::runtime_error("cannot write dataset '" + name_ + "'" + (why.empty() ? "" : ": " + why));
  sum_ += local_checksum(offset, count, row_bytes_, data);
}

std::string RowsDataset::write_own(std::int64_t offset, std::int64_t count, const void* data) {
  if (count <= 0) return "";
  Handle fspace(H5Dget_space(d_.get()), H5Sclose);
  hsize_t start[2] = {static_cast<hsize_t>(offset), 0},
          cnt[2] = {static_cast<hsize_t>(count), static_cast<hsize_t>(width_)};
  Handle mspace(H5Screate_simple(width_ == 1 ? 1 : 2, cnt, nullptr), H5Sclose);
  H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start, nullptr, cnt, nullptr);
  if (H5Dwrite(d_.get(), type_, mspace.get(), fspace.get(), H5P_DEFAULT, data) < 0) {
    const std::string why = error_text();
    return why.empty() ? "failed" : why;
  }
  sum_ += local_checksum(offset, count, row_bytes_, data);
  return "";
}

std::uint64_t RowsDataset::finish(const Comm& comm) {
  std::uint64_t sum = sum_;  // (a sum of per-row hashes: the same over any slabs)
  MPI_Allreduce(MPI_IN_PLACE, &sum, 1, MPI_UINT64_T, MPI_SUM, comm.raw());
  Handle a(H5Aopen(d_.get(), "checksum", H5P_DEFAULT), H5Aclose);
  check(a.valid() ? H5Awrite(a.get(), H5T_NATIVE_UINT64, &sum) : -1, "cannot write attribute checksum");
  d_.reset();
  return sum;
}

void agree_written(const Comm& comm, const std::vector<RowsDataset>& columns, const std::vector<std::string>& why) {
  std::int64_t first = static_cast<std::int64_t>(why.size());
  for (size_t c = why.size(); c-- > 0;)
    if (!why[c].empty()) first = static_cast<std::int64_t>(c);
  first = -comm.max(-first);
  if (first >= static_cast<std::int64_t>(why.size())) return;
  const std::string& mine = why[static_cast<size_t>(first)];
  throw std::runtime_error("cannot write dataset '" + columns[static_cast<size_t>(first)].name() + "'" +
                           (mine.empty() ? "" : ": " + mine));
}

std::uint64_t write_rows(const Comm& comm, hid_t parent, const char* name, hid_t type, size_t elem_size,
                         std::int64_t total, int width, std::int64_t offset, std::int64_t count, const void* data,
                         const char* description) {
  RowsDataset d(parent, name, type, elem_size, total, width, description);
  d.write(comm, offset, count, data);
  return d.finish(comm);
}

void read_rows(const Comm& comm, hid_t parent, const char* name, hid_t type, size_t elem_size, std::int64_t total,
               int width, std::int64_t offset, std::int64_t count, void* data) {
  if (H5Lexists(parent, name, H5P_DEFAULT) <= 0)
    throw std::runtime_error(std::string("dataset '") + name + "' is missing");
  Handle d(H5Dopen2(parent, name, H5P_DEFAULT), H5Dclose);
  if (!d.valid()) throw std::runtime_error(std::string("cannot open dataset '") + name + "'");
  Handle fspace(H5Dget_space(d.get()), H5Sclose);
  const int rank = width == 1 ? 1 : 2;
  hsize_t dims[2] = {0, 0};
  if (H5Sget_simple_extent_ndims(fspace.get()) != rank || H5Sget_simple_extent_dims(fspace.get(), dims, nullptr) < 0 ||
      dims[0] != static_cast<hsize_t>(total) || (rank == 2 && dims[1] != static_cast<hsize_t>(width))) {
    throw std::runtime_error(std::string("dataset '") + name + "' has shape (" + std::to_string(dims[0]) +
                             (rank == 2 ? ", " + std::to_string(dims[1]) : std::string()) + "), expected (" +
                             std::to_string(total) + (rank == 2 ? ", " + std::to_string(width) : std::string()) + ")");
  }
  hsize_t start[2] = {static_cast<hsize_t>(offset), 0},
          cnt[2] = {static_cast<hsize_t>(count), static_cast<hsize_t>(width)};
  Handle mspace(H5Screate_simple(rank, cnt, nullptr), H5Sclose);
  if (count > 0) {
    H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start, nullptr, cnt, nullptr);
  } else {
    H5Sselect_none(fspace.get());
    H5Sselect_none(mspace.get());
  }
  Handle x = collective();
  // A damaged block may fail on one rank only: agree before anyone throws (or all would hang).
  const bool failed = total > 0 && H5Dread(d.get(), type, mspace.get(), fspace.get(), x.get(), data) < 0;
  if (comm.any(failed))
    throw std::runtime_error(std::string("cannot read dataset '") + name + "' (the file is damaged)");
  std::uint64_t stored = 0;
  read_attribute_u64(d.get(), "checksum", &stored, 1);
  const std::uint64_t sum = checksum(comm, offset, count, elem_size * static_cast<size_t>(width), data);
  if (sum != stored)
    throw std::runtime_error(std::string("dataset '") + name +
                             "' does not match its checksum (the file was changed or damaged)");
}

}  // namespace pardem::io::h5
