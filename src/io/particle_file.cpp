#include "pardem/io/particle_file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"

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
bool looks_like_lammps(std::istream& in) {
  std::string line;
  std::getline(in, line);  // the title, whatever it says
  for (int k = 0; k < 64 && std::getline(in, line); ++k) {
    std::istringstream ss(line.substr(0, line.find('#')));
    std::string count, word, more;
    if (!(ss >> count)) continue;
    const bool integer = std::all_of(count.begin(), count.end(), [](unsigned char c) { return std::isdigit(c); });
    return integer && ss >> word && word == "atoms" && !(ss >> more);
  }
  return false;
}

}  // namespace

ParticleSet read_particle_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open particle file", kExitCheckpoint);
  char head[8] = {};
  in.read(head, sizeof head);
  if (in.gcount() == 8 && std::memcmp(head, "\x89HDF\r\n\x1a\n", 8) == 0)
    throw Error(path + " is an HDF5 file: pardem-mpi checkpoints are read by the checkpoint reader", kExitCheckpoint);
  const std::string ext = extension_of(path);
  if (ext == "csv") return read_particle_csv(path);
  if (ext == "data" || ext == "lmp" || ext == "lammps") return read_lammps_data(path);
  in.clear();
  in.seekg(0);
  if (looks_like_lammps(in)) return read_lammps_data(path);
  throw Error(path +
                  ": unknown particle file format; supported are CSV particle files (.csv) and LAMMPS data "
                  "files with atom_style sphere (.data, .lmp, .lammps, or a title line followed by 'N atoms')",
              kExitCheckpoint);
}

ParticleSet read_particle_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open particle file", kExitCheckpoint);
  ParticleSet set;
  std::string line;
  int lineno = 0;
  bool have_box = false;
  std::vector<std::string> header;
  std::map<std::string, int> col;
  std::set<GlobalId> ids;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (line[0] == '#') {
      std::istringstream ss(line.substr(1));
      std::string word;
      ss >> word;
      if (word == "box") {
        if (!(ss >> set.box[0] >> set.box[1] >> set.box[2]) || !(set.box.minCoeff() > 0))
          fail(path, lineno, "'# box' needs three positive lengths");
        have_box = true;
      }
      continue;
    }
    if (header.empty()) {
      header = split_csv(line);
      for (size_t k = 0; k < header.size(); ++k) col[header[k]] = static_cast<int>(k);
      for (const char* need : {"id", "radius", "x", "y", "z"})
        if (!col.count(need)) fail(path, lineno, std::string("header lacks column '") + need + "'");
      for (const auto& [name, k] : col) {
        static const std::set<std::string> known{"id", "radius", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz"};
        if (!known.count(name)) fail(path, lineno, "unknown column '" + name + "'");
      }
      continue;
    }
    const auto cells = split_csv(line);
    if (cells.size() != header.size())
      fail(path, lineno, format("%zu values, the header has %zu columns", cells.size(), header.size()));
    auto get = [&](const char* name, double dflt) {
      auto it = col.find(name);
      return it == col.end() ? dflt : number(path, lineno, name, cells[it->second]);
    };
    ParticleRecord r;
    const double id = get("id", -1);
    if (!(id >= 0 && id < 4294967295.0 && id == std::floor(id)))
      fail(path, lineno, "column 'id': must be a non-negative integer");
    r.id = static_cast<GlobalId>(id);
    if (!ids.insert(r.id).second) fail(path, lineno, format("id %u appears twice", r.id));
    r.radius = get("radius", 0);
    if (!(r.radius > 0)) fail(path, lineno, "column 'radius': must be > 0");
    r.x = Vec3(get("x", 0), get("y", 0), get("z", 0));
    r.v = Vec3(get("vx", 0), get("vy", 0), get("vz", 0));
    r.w = Vec3(get("wx", 0), get("wy", 0), get("wz", 0));
    set.particles.push_back(r);
  }
  if (!have_box) fail(path, lineno, "no '# box Lx Ly Lz' line");
  if (set.particles.empty()) fail(path, lineno, "no particles");
  return set;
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
