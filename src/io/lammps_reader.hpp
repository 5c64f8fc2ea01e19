#pragma once
// The line-by-line part of the LAMMPS data reader (lammps_data.cpp): the header, the section
// lines and the atoms and velocities of one rank's lines; lammps_read.cpp runs it on the ranks
// and makes the checks that need the whole file. Private to io/.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "id_sort.hpp"
#include "pardem/core/types.hpp"

namespace pardem::io {

std::vector<std::string> words_of(const std::string& s);
// A line that opens a section ("Atoms", "Pair Coeffs", ...): its words before any '#'.
bool is_section(const std::vector<std::string>& w);
[[noreturn]] void fail(const std::string& path, std::int64_t line, const std::string& what);

class LammpsReader {
 public:
  enum class Section { Header, Atoms, Velocities, Skipped };

  LammpsReader(const std::string& path, std::int64_t size) : path_(path), size_(size) {}

  // One line after the title.
  void line(std::int64_t no, const std::string& text);
  // The section a section line opens, without its checks (made by the rank that reads it): how
  // a rank learns in which section its first line is.
  void pass_section(std::int64_t no, const std::string& name);
  // At the end of a file without sections.
  void check_header() const;

  Section section() const { return section_; }
  long long atoms() const { return atoms_; }  // the header's count
  std::int64_t atoms_header_line() const;     // the line of "N atoms"
  std::int64_t atoms_line() const { return atoms_line_; }
  std::int64_t velocities_line() const { return velocities_line_; }
  Vec3 box() const { return hi_ - lo_; }
  // The atom lines of the right column count read (the last maybe refused after that).
  std::int64_t atom_lines() const { return atom_lines_; }
  std::int64_t last_atom_line() const { return last_atom_line_; }
  std::vector<AtomRow>& atoms_read() { return atoms_read_; }
  std::vector<VelocityRow>& velocities_read() { return velocities_read_; }

 private:
  [[noreturn]] void fail(const std::string& what) const { io::fail(path_, line_, what); }
  [[noreturn]] void fail(std::int64_t line, const std::string& what) const { io::fail(path_, line, what); }
  void section(const std::string& name, const std::string& comment);
  void header(const std::vector<std::string>& w);
  void count(const std::string& key, const std::string& value);
  void atom(const std::vector<std::string>& w);
  void velocity(const std::vector<std::string>& w);
  double number(const std::vector<std::string>& w, size_t k, const char* col) const;
  long long integer(const std::vector<std::string>& w, size_t k, const char* col) const;
  GlobalId id(const std::vector<std::string>& w) const;

  const std::string& path_;
  std::int64_t size_;  // of the file
  std::int64_t line_ = 0;
  Section section_ = Section::Header;
  std::map<std::string, std::int64_t> seen_;  // header keyword -> its line
  long long atoms_ = -1, types_ = -1;
  Vec3 lo_ = Vec3::Zero(), hi_ = Vec3::Zero();
  std::int64_t atoms_line_ = 0, velocities_line_ = 0;
  std::int64_t atom_lines_ = 0, last_atom_line_ = 0;
  std::vector<AtomRow> atoms_read_;
  std::vector<VelocityRow> velocities_read_;
};

}  // namespace pardem::io
