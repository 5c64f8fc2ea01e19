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

#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/io/checkpoint.hpp"
#include "pardem/io/input_file.hpp"
#include "particle_ids.hpp"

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

[[noreturn]] void fail(const std::string& path, int line, const std::string& what) {
  throw Error(format("%s:%d: %s", path.c_str(), line, what.c_str()), kExitCheckpoint);
}

double number(const std::string& path, int line, const std::string& col, const std::string& s) {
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

// One pass over a CSV particle file, line by line (read_share calls it once or twice).
class CsvReader {
 public:
  CsvReader(const std::string& path, Keep keep, IdLines* ids) : path_(path), keep_(std::move(keep)), ids_(ids) {}

  void line(int no, const std::string& line) {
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
    ParticleRecord r;
    const double id = get("id", -1);
    if (!(id >= 0 && id < 4294967295.0 && id == std::floor(id)))
      fail(path_, no, "column 'id': must be a non-negative integer");
    r.id = static_cast<GlobalId>(id);
    r.radius = get("radius", 0);
    if (!(r.radius > 0)) fail(path_, no, "column 'radius': must be > 0");
    r.x = Vec3(get("x", 0), get("y", 0), get("z", 0));
    r.v = Vec3(get("vx", 0), get("vy", 0), get("vz", 0));
    r.w = Vec3(get("wx", 0), get("wy", 0), get("wz", 0));
    ++set_.total;
    if (ids_) ids_->add(r.id, no);
    if (keep_(r.id)) set_.particles.push_back(r);
  }

  ParticleSet finish() {
    IdLines::Repeat twice;
    if (ids_ && ids_->sort_and_find_repeat(twice)) fail(path_, twice.line, format("id %u appears twice", twice.id));
    if (!have_box_) fail(path_, lineno_, "no '# box Lx Ly Lz' line");
    if (set_.total == 0) fail(path_, lineno_, "no particles");
    return std::move(set_);
  }

 private:
  void comment(const std::string& line) {
    std::istringstream ss(line.substr(1));
    std::string word;
    ss >> word;
    if (word != "box") return;
    if (!(ss >> set_.box[0] >> set_.box[1] >> set_.box[2]) || !(set_.box.minCoeff() > 0))
      fail(path_, lineno_, "'# box' needs three positive lengths");
    have_box_ = true;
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
  Keep keep_;
  IdLines* ids_;
  int lineno_ = 0;
  bool have_box_ = false;
  std::vector<std::string> header_;
  std::map<std::string, int> col_;
  ParticleSet set_;
};

}  // namespace

ParticleSet read_particle_file(const std::string& path, Share share) {
  { LineReader probe(path, "a particle file"); }  // (refuses a missing file and what is no regular file)
  if (is_hdf5_file(path))
    throw Error(path + " is an HDF5 file: pardem-mpi checkpoints are read by the checkpoint reader", kExitCheckpoint);
  const std::string ext = extension_of(path);
  if (ext == "csv") return read_particle_csv(path, share);
  if (ext == "data" || ext == "lmp" || ext == "lammps") return read_lammps_data(path, share);
  bool lammps = false;
  try {
    LineReader in(path, "a particle file");
    lammps = looks_like_lammps(in);
  } catch (const Error&) {
    lammps = false;  // binary or endless lines: no format of ours
  }
  if (lammps) return read_lammps_data(path, share);
  throw Error(path +
                  ": unknown particle file format; supported are CSV particle files (.csv) and LAMMPS data "
                  "files with atom_style sphere (.data, .lmp, .lammps, or a title line followed by 'N atoms')",
              kExitCheckpoint);
}

ParticleSet read_particle_csv(const std::string& path, Share share) {
  return read_share(path, share, [&](Keep keep, IdLines* ids) {
    LineReader in(path, "a CSV particle file");
    CsvReader reader(path, std::move(keep), ids);
    for (std::string line; in.next(line);) reader.line(in.number(), line);
    return reader.finish();
  });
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
