// read_lammps_data (pardem/io/particle_file.hpp) on the ranks of a Comm: every rank streams the
// title and the header up to the first section line; the rest is read by byte ranges
// (parallel_read.hpp). A first pass counts each range's lines and notes its section lines; all
// ranks get all section lines (few), so each knows the section its first line is in. The checks
// that need the whole file (repeated ids, counts against the header, velocities matched by id)
// are made on the ranks after the sort by id (id_sort.hpp), the earliest offending line winning.
#include <cctype>
#include <cstring>
#include <memory>

#include "id_sort.hpp"
#include "lammps_reader.hpp"
#include "parallel_read.hpp"
#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/io/input_file.hpp"
#include "pardem/io/particle_file.hpp"

namespace pardem::io {

namespace {

constexpr const char* kWhat = "a LAMMPS data file";

struct SectionLine {
  std::int64_t line;
  std::string name;
};

std::vector<char> pack(const std::vector<SectionLine>& lines) {
  std::vector<char> out;
  for (const SectionLine& s : lines) {
    const std::int64_t head[2] = {s.line, static_cast<std::int64_t>(s.name.size())};
    out.insert(out.end(), reinterpret_cast<const char*>(head), reinterpret_cast<const char*>(head + 2));
    out.insert(out.end(), s.name.begin(), s.name.end());
  }
  return out;
}

std::vector<SectionLine> unpack(const std::vector<char>& bytes) {
  std::vector<SectionLine> lines;
  for (size_t at = 0; at + 2 * sizeof(std::int64_t) <= bytes.size();) {
    std::int64_t head[2];
    std::memcpy(head, bytes.data() + at, sizeof head);
    at += sizeof head;
    lines.push_back({head[0], std::string(bytes.data() + at, static_cast<size_t>(head[1]))});
    at += static_cast<size_t>(head[1]);
  }
  return lines;
}

// The first pass over a range: its lines, and its section lines (numbered from 1 in the range).
// A line the LineReader refuses ends the count: the reading pass refuses it again, with its
// number, and what the ranks after this one count no longer matters.
std::int64_t scan(const std::string& path, const Range& range, std::vector<SectionLine>& found) {
  std::int64_t n = 0;
  try {
    each_line(path, kWhat, range, [&](std::int64_t, const std::string& text) {
      ++n;
      const auto b = text.find_first_not_of(" \t\r\f\v");
      if (b == std::string::npos ||
          !(std::isalpha(static_cast<unsigned char>(text[b])) || text.find("Coeffs") != std::string::npos))
        return;
      const auto w = words_of(text.substr(0, text.find('#')));
      if (is_section(w)) found.push_back({n, w.size() == 1 ? w[0] : w[0] + " " + w[1]});
    });
  } catch (const Error&) {}
  return n;
}

std::string at_line(const std::string& path, std::int64_t line, const std::string& what) {
  return format("%s:%lld: %s", path.c_str(), static_cast<long long>(line), what.c_str());
}

// The second pass: the range's lines through the reader. An error stops it; "more atoms than
// the header declares" needs the count of atom lines before this rank's, and wins over an error
// found later on the same rank or on its own line (it is checked before the columns are read).
void read_range(const Comm& comm, const std::string& path, const Range& range, LammpsReader& reader) {
  std::unique_ptr<Error> failed;
  std::int64_t started = 0, done = 0, failed_line = 0;
  try {
    each_line(path, kWhat, range, [&](std::int64_t no, const std::string& text) {
      started = no;
      reader.line(no, text);
      done = no;
    });
  } catch (const Error& e) {
    failed = std::make_unique<Error>(e);
    failed_line = started != done ? started : std::max(done, range.lines_before) + 1;
  }
  const std::int64_t k = reader.atoms() - comm.exscan(reader.atom_lines());
  if (reader.atoms() >= 0 && k >= 0 && k < reader.atom_lines()) {
    const auto& rows = reader.atoms_read();
    const std::int64_t line =
        k < static_cast<std::int64_t>(rows.size()) ? rows[static_cast<size_t>(k)].line : reader.last_atom_line();
    if (!failed || line <= failed_line)
      failed =
          std::make_unique<Error>(at_line(path, line,
                                          format("more atoms than the header (line %lld) declares (%lld)",
                                                 static_cast<long long>(reader.atoms_header_line()), reader.atoms())),
                                  kExitCheckpoint);
  }
  agree(comm, failed.get());
}

// One velocity per atom (the counts agree): refuses the first line, in file order, of a velocity
// for an id that is no atom's, or of a second velocity for an id; gives the atoms theirs.
void match_velocities(const Comm& comm, const std::string& path, std::vector<AtomRow>& atoms,
                      const std::vector<VelocityRow>& velocities) {
  std::int64_t bad = 0;
  std::string what;
  size_t a = 0;
  for (size_t k = 0; k < velocities.size();) {
    const VelocityRow& v = velocities[k];
    size_t next = k + 1;
    while (next < velocities.size() && velocities[next].id == v.id) ++next;
    while (a < atoms.size() && atoms[a].id < v.id) ++a;
    const bool known = a < atoms.size() && atoms[a].id == v.id;
    if (!known && (bad == 0 || v.line < bad)) {
      bad = v.line;
      what = format("velocity for id %u, which is not in the Atoms section", v.id);
    } else if (known && next > k + 1 && (bad == 0 || velocities[k + 1].line < bad)) {
      bad = velocities[k + 1].line;
      what = format("second velocity for id %u (first on line %lld)", v.id, static_cast<long long>(v.line));
    }
    if (known) {
      std::memcpy(atoms[a].v, v.v, sizeof v.v);
      std::memcpy(atoms[a].w, v.w, sizeof v.w);
    }
    k = next;
  }
  throw_earliest(comm, bad, at_line(path, bad, what));
}

}  // namespace

ParticleSet read_lammps_data(const std::string& path, const Comm& comm) {
  std::unique_ptr<LammpsReader> reader;
  std::int64_t from = 0, before = 0, size = 0;
  together(comm, [&] {  // (the same on every rank: the title, the header, the first section line)
    LineReader in(path, kWhat);
    reader = std::make_unique<LammpsReader>(path, in.size());
    for (std::string text; reader->section() == LammpsReader::Section::Header && in.next(text);)
      if (in.number() > 1) reader->line(in.number(), text);  // line 1 is the title
    if (in.number() == 0) fail(path, 1, "empty file: not a LAMMPS data file");
    from = in.offset(), before = in.number(), size = in.size();
  });
  const bool sections = reader->section() != LammpsReader::Section::Header;
  Range range;
  std::vector<SectionLine> found;
  std::int64_t mine = 0;
  together(comm, [&] {
    range = own_range(comm, path, from, size);
    mine = scan(path, range, found);
  });
  const std::int64_t lines = number_lines(comm, range, before, mine);
  for (SectionLine& s : found) s.line += range.lines_before;
  for (const SectionLine& s : unpack(allgather_bytes(comm, pack(found))))
    if (s.line <= range.lines_before) reader->pass_section(s.line, s.name);
  read_range(comm, path, range, *reader);
  if (!sections) reader->check_header();  // (the same on every rank: all of the file was header)

  Held held;
  std::vector<AtomRow>& read = reader->atoms_read();
  held.add(static_cast<std::int64_t>(read.size() + reader->velocities_read().size()));
  sort_by_id(read);
  const IdSplit split = IdSplit::of(comm, read);
  // Velocities first: the atoms then travel while this rank's velocity lines are freed.
  std::vector<VelocityRow> velocities = route_by_id(comm, split, reader->velocities_read(), held);
  std::vector<AtomRow> atoms = route_by_id(comm, split, read, held);
  Repeat twice;
  const bool repeat = first_repeat(atoms, twice);
  throw_earliest(
      comm, repeat ? twice.line : 0,
      at_line(path, twice.line,
              format("id %u appears twice (first on line %lld)", twice.id, static_cast<long long>(twice.first))));
  // (0 or the first such line on every rank; the last rank has seen them all)
  const std::int64_t atoms_line = comm.max(reader->atoms_line());
  const std::int64_t velocities_line = comm.max(reader->velocities_line());
  if (!atoms_line) fail(path, lines, "no Atoms section");
  ParticleSet set;
  set.total = comm.sum(static_cast<std::int64_t>(atoms.size()));
  if (set.total != reader->atoms())
    fail(path, atoms_line,
         format("the Atoms section has %lld atoms, the header (line %lld) declares %lld",
                static_cast<long long>(set.total), static_cast<long long>(reader->atoms_header_line()),
                reader->atoms()));
  if (set.total == 0) fail(path, atoms_line, "no particles");
  const std::int64_t nv = comm.sum(static_cast<std::int64_t>(velocities.size()));
  if (velocities_line && nv != set.total)
    fail(path, velocities_line,
         format("the Velocities section has %lld lines for %lld atoms (header line %lld): one per atom is needed",
                static_cast<long long>(nv), reader->atoms(), static_cast<long long>(reader->atoms_header_line())));
  match_velocities(comm, path, atoms, velocities);
  held.drop(static_cast<std::int64_t>(velocities.size()));
  std::vector<VelocityRow>().swap(velocities);
  set.box = reader->box();
  return block_of(comm, atoms, held, set);
}

}  // namespace pardem::io
