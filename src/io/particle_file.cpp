#include "pardem/io/particle_file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "id_sort.hpp"
#include "parallel_read.hpp"
#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/io/checkpoint.hpp"
#include "pardem/io/input_file.hpp"

namespace pardem::io {

namespace {

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream ss(line);
  while (std::getline(ss, cell, ',')) {
    const auto b = cell.find_first_not_of(" \t\r");
    const auto e = cell.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
  }
  return out;
}

[[noreturn]] void fail(const std::string& path, std::int64_t line, const std::string& what) {
  throw Error(format("%s:%lld: %s", path.c_str(), static_cast<long long>(line), what.c_str()), kExitCheckpoint);
}

double number(const std::string& path, std::int64_t line, const std::string& col, const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(v))
    fail(path, line, "column '" + col + "': '" + s + "' is not a finite number");
  return v;
}

// Lower-case extension of the file name ("" if none).
std::string extension_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  const auto dot = name.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : name.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

// True if, after the title line, the first line with more than a comment is "<int> atoms": a
// LAMMPS data file whatever its name.
bool looks_like_lammps(LineReader& in) {
  std::string line;
  in.next(line);  // the title, whatever it says
  for (int k = 0; k < 64 && in.next(line); ++k) {
    std::istringstream ss(line.substr(0, line.find('#')));
    std::string count, word, more;
    if (!(ss >> count)) continue;
    const bool integer = std::all_of(count.begin(), count.end(), [](unsigned char c) { return std::isdigit(c); });
    return integer && ss >> word && word == "atoms" && !(ss >> more);
  }
  return false;
}

// A CSV particle file, line by line: every rank the header part, then the lines of its range.
class CsvReader {
 public:
  explicit CsvReader(const std::string& path) : path_(path) {}
  bool has_header() const { return !header_.empty(); }

  void line(std::int64_t no, const std::string& line) {
    lineno_ = no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) return;
    if (line[0] == '#') return comment(line);
    if (header_.empty()) return header(line);
    const auto cells = split_csv(line);
    if (cells.size() != header_.size())
      fail(path_, no, format("%zu values, the header has %zu columns", cells.size(), header_.size()));
    auto get = [&](const char* name, double dflt) {
      auto it = col_.find(name);
      return it == col_.end() ? dflt : number(path_, no, name, cells[it->second]);
    };
    AtomRow r;
    const double id = get("id", -1);
    if (!(id >= 0 && id < 4294967295.0 && id == std::floor(id)))
      fail(path_, no, "column 'id': must be a non-negative integer");
    r.id = static_cast<GlobalId>(id);
    r.line = no;
    r.radius = get("radius", 0);
    if (!(r.radius > 0)) fail(path_, no, "column 'radius': must be > 0");
    static const char* const names[3][3] = {{"x", "y", "z"}, {"vx", "vy", "vz"}, {"wx", "wy", "wz"}};
    for (int a = 0; a < 3; ++a) r.x[a] = get(names[0][a], 0);
    for (int a = 0; a < 3; ++a) r.v[a] = get(names[1][a], 0);
    for (int a = 0; a < 3; ++a) r.w[a] = get(names[2][a], 0);
    rows_.push_back(r);
  }

  std::vector<AtomRow>& rows() { return rows_; }
  // Collective: the box of the last '# box' line in the file (false: none).
  bool agree_on_box(const Comm& comm, Vec3& box) const {
    struct {
      long line;
      int rank;
    } in{box_line_, comm.rank()}, out{};
    MPI_Allreduce(&in, &out, 1, MPI_LONG_INT, MPI_MAXLOC, comm.raw());
    box = box_;
    MPI_Bcast(box.data(), 3, MPI_DOUBLE, out.rank, comm.raw());
    return out.line > 0;
  }

 private:
  void comment(const std::string& line) {
    std::istringstream ss(line.substr(1));
    std::string word;
    ss >> word;
    if (word != "box") return;
    if (!(ss >> box_[0] >> box_[1] >> box_[2]) || !(box_.minCoeff() > 0))
      fail(path_, lineno_, "'# box' needs three positive lengths");
    box_line_ = static_cast<long>(lineno_);
  }

  void header(const std::string& line) {
    header_ = split_csv(line);
    for (size_t k = 0; k < header_.size(); ++k) col_[header_[k]] = static_cast<int>(k);
    for (const char* need : {"id", "radius", "x", "y", "z"})
      if (!col_.count(need)) fail(path_, lineno_, std::string("header lacks column '") + need + "'");
    static const std::set<std::string> known{"id", "radius", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz"};
    for (const auto& [name, k] : col_)
      if (!known.count(name)) fail(path_, lineno_, "unknown column '" + name + "'");
  }

  const std::string& path_;
  std::int64_t lineno_ = 0;
  long box_line_ = 0;  // of the last '# box' line read
  Vec3 box_ = Vec3::Zero();
  std::vector<std::string> header_;
  std::map<std::string, int> col_;
  std::vector<AtomRow> rows_;
};

}  // namespace

ParticleSet read_particle_file(const std::string& path, const Comm& comm) {
  { LineReader probe(path, "a particle file"); }  // (refuses a missing file and what is no regular file)
  if (is_hdf5_file(path))
    throw Error(path + " is an HDF5 file: pardem-mpi checkpoints are read by the checkpoint reader", kExitCheckpoint);
  const std::string ext = extension_of(path);
  if (ext == "csv") return read_particle_csv(path, comm);
  if (ext == "data" || ext == "lmp" || ext == "lammps") return read_lammps_data(path, comm);
  bool lammps = false;
  try {
    LineReader in(path, "a particle file");
    lammps = looks_like_lammps(in);
  } catch (const Error&) {
    lammps = false;  // binary or endless lines: no format of ours
  }
  if (lammps) return read_lammps_data(path, comm);
  throw Error(path +
                  ": unknown particle file format; supported are CSV particle files (.csv) and LAMMPS data "
                  "files with atom_style sphere (.data, .lmp, .lammps, or a title line followed by 'N atoms')",
              kExitCheckpoint);
}

ParticleSet read_particle_csv(const std::string& path, const Comm& comm) {
  static const char* const what = "a CSV particle file";
  CsvReader reader(path);
  std::int64_t from = 0, before = 0, size = 0;
  together(comm, [&] {  // (the same on every rank: the comments and the header)
    LineReader in(path, what);
    for (std::string line; !reader.has_header() && in.next(line);) reader.line(in.number(), line);
    from = in.offset(), before = in.number(), size = in.size();
  });
  Range range;
  std::int64_t mine = 0;
  together(comm, [&] {
    range = own_range(comm, path, from, size);
    try {
      each_line(path, what, range, [&](std::int64_t, const std::string&) { ++mine; });
    } catch (const Error&) {  // (found again by the reading pass, with its line number)
    }
  });
  const std::int64_t lines = number_lines(comm, range, before, mine);
  together(comm, [&] {
    reader.rows().reserve(static_cast<size_t>(mine));
    each_line(path, what, range, [&](std::int64_t no, const std::string& text) { reader.line(no, text); });
  });
  ParticleSet set;
  const bool box = reader.agree_on_box(comm, set.box);
  Held held;
  held.add(static_cast<std::int64_t>(reader.rows().size()));
  sort_by_id(reader.rows());
  std::vector<AtomRow> rows = route_by_id(comm, IdSplit::of(comm, reader.rows()), reader.rows(), held);
  Repeat twice;
  const bool repeat = first_repeat(rows, twice);
  throw_earliest(comm, repeat ? twice.line : 0,
                 format("%s:%lld: id %u appears twice", path.c_str(), static_cast<long long>(twice.line), twice.id));
  if (!box) fail(path, lines, "no '# box Lx Ly Lz' line");
  set.total = comm.sum(static_cast<std::int64_t>(rows.size()));
  if (set.total == 0) fail(path, lines, "no particles");
  return block_of(comm, rows, held, set);
}

void write_particle_csv(const std::string& path, const ParticleSet& set) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw Error("cannot write particle file " + path);
    out.precision(17);
    out << "# box " << set.box[0] << " " << set.box[1] << " " << set.box[2] << "\n";
    out << "id,radius,x,y,z,vx,vy,vz,wx,wy,wz\n";
    for (const auto& r : set.particles)
      out << r.id << "," << r.radius << "," << r.x[0] << "," << r.x[1] << "," << r.x[2] << "," << r.v[0] << ","
          << r.v[1] << "," << r.v[2] << "," << r.w[0] << "," << r.w[1] << "," << r.w[2] << "\n";
    if (!out) throw Error("cannot write particle file " + path);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw Error("cannot rename " + tmp + " to " + path);
}

}  // namespace pardem::io
