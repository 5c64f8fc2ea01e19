// LAMMPS data files, atom_style sphere (declared in pardem/io/particle_file.hpp): the reading of
// lines (lammps_reader.hpp) and the writer. lammps_read.cpp runs the reader on the ranks.
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "lammps_reader.hpp"
#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/io/particle_file.hpp"

namespace pardem::io {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\f\v");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r\f\v") - b + 1);
}

std::string join(const std::vector<std::string>& w, size_t from) {
  std::string s;
  for (size_t k = from; k < w.size(); ++k) s += (k > from ? " " : "") + w[k];
  return s;
}

bool to_double(const std::string& s, double& v) {
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return !s.empty() && *end == '\0' && std::isfinite(v);
}

bool to_int(const std::string& s, long long& v) {
  char* end = nullptr;
  errno = 0;
  v = std::strtoll(s.c_str(), &end, 10);
  return !s.empty() && *end == '\0' && errno == 0;
}

[[noreturn]] void not_lammps(const std::string& path, std::int64_t line, const std::vector<std::string>& w) {
  fail(path, line,
       "not a LAMMPS data file: expected a header line such as '20 atoms' after the title line, "
       "found '" +
           join(w, 0) + "'");
}

}  // namespace

void fail(const std::string& path, std::int64_t line, const std::string& what) {
  throw Error(format("%s:%lld: %s", path.c_str(), static_cast<long long>(line), what.c_str()), kExitCheckpoint);
}

std::vector<std::string> words_of(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream ss(s);
  for (std::string w; ss >> w;) out.push_back(w);
  return out;
}

bool is_section(const std::vector<std::string>& w) {
  static const std::set<std::string> sections{"Atoms",  "Velocities", "Masses", "Ellipsoids", "Lines",    "Triangles",
                                              "Bodies", "Bonds",      "Angles", "Dihedrals",  "Impropers"};
  return (w.size() == 1 && sections.count(w[0])) || (w.size() == 2 && w[1] == "Coeffs");
}

void LammpsReader::line(std::int64_t no, const std::string& text) {
  line_ = no;
  const auto hash = text.find('#');
  const auto w = words_of(text.substr(0, hash));
  if (w.empty()) return;
  const std::string name = join(w, 0);
  if (is_section(w)) {
    section(name, hash == std::string::npos ? "" : trim(text.substr(hash + 1)));
    return;
  }
  // Where data lines are numbers anyway, a word is a misspelt section (or no LAMMPS file at
  // all); in Atoms and Velocities it is data with a wrong id.
  if (std::isalpha(static_cast<unsigned char>(w[0][0])) &&
      (section_ == Section::Header || section_ == Section::Skipped)) {
    if (seen_.empty()) not_lammps(path_, line_, w);  // e.g. a CSV header
    fail("unknown section '" + name + "'");
  }
  switch (section_) {
    case Section::Header:
      return header(w);
    case Section::Atoms:
      return atom(w);
    case Section::Velocities:
      return velocity(w);
    case Section::Skipped:
      return;
  }
}

void LammpsReader::pass_section(std::int64_t no, const std::string& name) {
  if (name == "Atoms") {
    if (!atoms_line_) atoms_line_ = no;
    section_ = Section::Atoms;
  } else if (name == "Velocities") {
    if (!velocities_line_) velocities_line_ = no;
    section_ = Section::Velocities;
  } else {
    section_ = Section::Skipped;  // (Coeffs; anything else is refused where it is)
  }
}

std::int64_t LammpsReader::atoms_header_line() const {
  const auto it = seen_.find("atoms");
  return it == seen_.end() ? 0 : it->second;
}

void LammpsReader::section(const std::string& name, const std::string& comment) {
  if (section_ == Section::Header) check_header();
  if (name == "Atoms") {
    if (!comment.empty() && comment != "sphere")
      fail("the Atoms section is for atom_style '" + comment + "'; only atom_style sphere is supported");
    if (atoms_line_) fail(format("a second Atoms section (the first is on line %lld)", (long long)atoms_line_));
    atoms_line_ = line_;
    section_ = Section::Atoms;
  } else if (name == "Velocities") {
    if (velocities_line_)
      fail(format("a second Velocities section (the first is on line %lld)", (long long)velocities_line_));
    velocities_line_ = line_;
    section_ = Section::Velocities;
  } else if (name == "Masses") {
    // As in LAMMPS: a sphere's mass comes from its diameter and density.
    fail("a Masses section: atom_style sphere has no per-type masses (a file of another atom_style?)");
  } else if (name.size() > 7 && name.compare(name.size() - 7, 7, " Coeffs") == 0) {
    section_ = Section::Skipped;  // force-field parameters: pardem-mpi has its own contact law
  } else {
    fail("section '" + name +
         "' is not supported (atom_style sphere files have Atoms, Velocities and ... "
         "Coeffs sections)");
  }
}

// One header line: numbers followed by a keyword ("20 atoms", "0 10 xlo xhi").
void LammpsReader::header(const std::vector<std::string>& w) {
  size_t k = 0;
  for (double d; k < w.size() && to_double(w[k], d);) ++k;
  const std::string key = join(w, k);
  static const std::map<std::string, int> arity{{"atoms", 1},
                                                {"atom types", 1},
                                                {"bonds", 1},
                                                {"angles", 1},
                                                {"dihedrals", 1},
                                                {"impropers", 1},
                                                {"ellipsoids", 1},
                                                {"lines", 1},
                                                {"triangles", 1},
                                                {"bodies", 1},
                                                {"bond types", 1},
                                                {"angle types", 1},
                                                {"dihedral types", 1},
                                                {"improper types", 1},
                                                {"xlo xhi", 2},
                                                {"ylo yhi", 2},
                                                {"zlo zhi", 2},
                                                {"xy xz yz", 3},
                                                {"extra bond per atom", 1},
                                                {"extra angle per atom", 1},
                                                {"extra dihedral per atom", 1},
                                                {"extra improper per atom", 1},
                                                {"extra special per atom", 1}};
  const auto it = arity.find(key);
  if (it == arity.end()) {
    if (seen_.empty()) not_lammps(path_, line_, w);
    fail("unknown header line '" + join(w, 0) + "'");
  }
  if (k != static_cast<size_t>(it->second))
    fail(format("'%s' needs %d number(s) before it, found %zu", key.c_str(), it->second, k));
  if (!seen_.emplace(key, line_).second)
    fail(format("'%s' is given twice (first on line %lld)", key.c_str(), static_cast<long long>(seen_[key])));
  if (it->second == 1) return count(key, w[0]);
  double a, b, c = 0;
  to_double(w[0], a);
  to_double(w[1], b);
  if (key == "xy xz yz") {
    to_double(w[2], c);
    if (a != 0 || b != 0 || c != 0) fail("triclinic boxes are not supported (xy xz yz must be 0)");
    return;
  }
  const std::string lo = key.substr(0, 3), hi = key.substr(4);
  if (!(b > a)) fail(format("%s: %s must be greater than %s", key.c_str(), hi.c_str(), lo.c_str()));
  lo_[key[0] - 'x'] = a;
  hi_[key[0] - 'x'] = b;
}

void LammpsReader::count(const std::string& key, const std::string& value) {
  long long n;
  if (!to_int(value, n) || n < 0) fail("'" + key + "': '" + value + "' is not a non-negative integer");
  if (key == "atoms") atoms_ = n;
  if (key == "atom types") types_ = n;
  // Silently dropping bonds or body data would run another system than the one in the file.
  for (const char* u : {"bonds", "angles", "dihedrals", "impropers", "ellipsoids", "lines", "triangles", "bodies"})
    if (key == u && n != 0)
      fail(format("%lld %s: %s are not supported (pardem-mpi reads atom_style sphere particles only)", n, u, u));
}

// At the end of the header: everything needed must have been given.
void LammpsReader::check_header() const {
  for (const char* need : {"atoms", "atom types", "xlo xhi", "ylo yhi", "zlo zhi"})
    if (!seen_.count(need))
      fail(std::string("the header has no '") + need + "' line" + (seen_.empty() ? " (not a LAMMPS data file?)" : ""));
  if (types_ < 1) fail(seen_.at("atom types"), "'atom types' must be at least 1");
  // Before any atom is read: the shortest atom line is "1 1 1 1 0 0 0\n".
  constexpr long long kShortestAtom = 14;
  if (atoms_ > size_ / kShortestAtom)
    fail(seen_.at("atoms"), format("%lld atoms need at least %lld bytes each, the file has %lld bytes: it is not "
                                   "what its header says (truncated?)",
                                   atoms_, kShortestAtom, static_cast<long long>(size_)));
}

void LammpsReader::atom(const std::vector<std::string>& w) {
  if (w.size() != 7 && w.size() != 10)
    fail(
        format("%zu columns; atom_style sphere has 7 (id type diameter density x y z) or 10 (with image "
               "flags ix iy iz)",
               w.size()));
  // (More atoms than the header declares: refused by lammps_read.cpp, which counts these lines
  // across the ranks.)
  ++atom_lines_;
  last_atom_line_ = line_;
  AtomRow r;
  r.line = line_;
  r.id = id(w);
  const long long type = integer(w, 1, "type");
  if (type < 1 || type > types_)
    fail(format("column 'type': %lld is not in 1..%lld (the header's atom types)", type, types_));
  const double diameter = number(w, 2, "diameter");
  if (!(diameter > 0)) fail("column 'diameter': '" + w[2] + "' must be > 0");
  r.radius = diameter / 2;
  r.density = number(w, 3, "density");
  if (!(r.density > 0)) fail("column 'density': '" + w[3] + "' must be > 0");
  static const char* const xyz[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) r.x[a] = number(w, 4 + a, xyz[a]) - lo_[a];
  for (size_t k = 7; k < w.size(); ++k) integer(w, k, k == 7 ? "ix" : k == 8 ? "iy" : "iz");  // checked, unused
  atoms_read_.push_back(r);
}

// Matched to the atoms by id in lammps_read.cpp: the section may come before Atoms.
void LammpsReader::velocity(const std::vector<std::string>& w) {
  if (w.size() != 7) fail(format("%zu columns; atom_style sphere velocities have 7 (id vx vy vz wx wy wz)", w.size()));
  VelocityRow v;
  v.line = line_;
  v.id = id(w);
  static const char* const names[6] = {"vx", "vy", "vz", "wx", "wy", "wz"};
  for (int a = 0; a < 3; ++a) v.v[a] = number(w, 1 + a, names[a]);
  for (int a = 0; a < 3; ++a) v.w[a] = number(w, 4 + a, names[3 + a]);
  velocities_read_.push_back(v);
}

double LammpsReader::number(const std::vector<std::string>& w, size_t k, const char* col) const {
  double v;
  if (!to_double(w[k], v)) fail(format("column '%s': '%s' is not a number", col, w[k].c_str()));
  return v;
}
long long LammpsReader::integer(const std::vector<std::string>& w, size_t k, const char* col) const {
  long long v;
  if (!to_int(w[k], v)) fail(format("column '%s': '%s' is not an integer", col, w[k].c_str()));
  return v;
}
GlobalId LammpsReader::id(const std::vector<std::string>& w) const {
  const long long v = integer(w, 0, "id");
  if (v < 1 || v > 4294967295LL) fail(format("column 'id': %lld is out of range (LAMMPS ids are 1..4294967295)", v));
  return static_cast<GlobalId>(v);
}

void write_lammps_data(const std::string& path, const ParticleSet& set, double density) {
  GlobalId shift = 0;  // LAMMPS ids start at 1
  for (const auto& r : set.particles) {
    if (r.id == 0) shift = 1;
    if (!(r.density > 0) && !(density > 0))
      throw Error(
          format("%s: particle %u has no density and the default density %g is not > 0", path.c_str(), r.id, density));
  }
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw Error("cannot write particle file " + path);
    out.precision(17);
    out << "LAMMPS data file written by pardem-mpi " PARDEM_VERSION ", atom_style sphere\n\n"
        << set.particles.size() << " atoms\n1 atom types\n\n";
    for (int a = 0; a < 3; ++a)
      out << "0 " << set.box[a] << " "
          << "xyz"[a] << "lo "
          << "xyz"[a] << "hi\n";
    out << "\nAtoms # sphere\n\n";
    for (const auto& r : set.particles)
      out << std::uint64_t{r.id} + shift << " 1 " << 2 * r.radius << " " << (r.density > 0 ? r.density : density) << " "
          << r.x[0] << " " << r.x[1] << " " << r.x[2] << " 0 0 0\n";
    out << "\nVelocities\n\n";
    for (const auto& r : set.particles)
      out << std::uint64_t{r.id} + shift << " " << r.v[0] << " " << r.v[1] << " " << r.v[2] << " " << r.w[0] << " "
          << r.w[1] << " " << r.w[2] << "\n";
    if (!out) throw Error("cannot write particle file " + path);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw Error("cannot rename " + tmp + " to " + path);
}

}  // namespace pardem::io
