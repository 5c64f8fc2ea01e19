// Particle files read by all ranks together (pardem/io/particle_file.hpp): on P ranks each rank
// reads its byte range and ends with a block of the id order, and together the blocks are the
// serial read's particles with the same run ids (places in id order); every bad file is refused
// with the serial read's message on every rank; no rank holds much more than 2 N / P records.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "pardem/core/error.hpp"
#include "pardem/io/particle_file.hpp"
#include "pardem/parallel/comm.hpp"

namespace {

namespace fs = std::filesystem;
using pardem::Comm;
using pardem::Error;
using pardem::GlobalId;
using namespace pardem::io;

using Read = ParticleSet (*)(const std::string&, const Comm&);

std::string fixture(const std::string& name) { return std::string(PARDEM_SOURCE_DIR) + "/tests/io/particles/" + name; }

// A directory all ranks see (named by rank 0's pid); rank 0 writes, everyone waits for it.
class ParallelRead : public ::testing::Test {
 protected:
  void SetUp() override {
    int pid = getpid();
    MPI_Bcast(&pid, 1, MPI_INT, 0, MPI_COMM_WORLD);
    dir_ = fs::path(::testing::TempDir()) / ("pardem-parallel-read-" + std::to_string(pid));
    if (world_.root()) fs::create_directories(dir_);
    world_.barrier();
  }
  void TearDown() override {
    world_.barrier();
    if (world_.root()) fs::remove_all(dir_);
  }
  std::string write(const std::string& name, const std::string& bytes) const {
    const std::string path = (dir_ / name).string();
    if (world_.root()) std::ofstream(path, std::ios::binary) << bytes;
    world_.barrier();
    return path;
  }
  Comm world_;
  fs::path dir_;
};

// `n` particles with distinct ids in random order (not dense, not from 0 or 1), positions and
// velocities with all their digits; every `every`-th line a comment or blank line.
struct Atom {
  GlobalId id;
  double d[10];  // radius, x, y, z, vx, vy, vz, wx, wy, wz
};
std::vector<Atom> atoms(std::uint64_t seed, size_t n) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<GlobalId> ids;
  for (GlobalId id : {7u, 3u, 1000u, 12u}) ids.push_back(id);
  while (ids.size() < n) ids.push_back(static_cast<GlobalId>(2000 + ids.size() * 7 + rng() % 5));  // (distinct)
  ids.resize(n);
  std::shuffle(ids.begin(), ids.end(), rng);
  std::vector<Atom> out;
  for (GlobalId id : ids) {
    Atom a{id, {}};
    a.d[0] = 0.1 + 0.2 * u(rng);
    for (int k = 1; k < 10; ++k) a.d[k] = (k < 4 ? 10 : 1) * u(rng) - (k < 4 ? 0 : 0.5);
    out.push_back(a);
  }
  return out;
}

std::string csv(const std::vector<Atom>& all, size_t every = 0, const char* eol = "\n") {
  std::ostringstream out;
  out.precision(17);
  out << "# particles" << eol << "# box 9 9 9" << eol << eol << "id,radius,x,y,z,vx,vy,vz,wx,wy,wz" << eol;
  for (size_t k = 0; k < all.size(); ++k) {
    if (every && k % every == every / 2) out << (k % 2 ? "# a comment, 1,2,3" : "  ") << eol;
    if (every && k == all.size() / 2) out << "# box 10 11 12" << eol;  // (the last one counts)
    out << all[k].id;
    for (double d : all[k].d) out << "," << d;
    out << eol;
  }
  return out.str();
}

enum class Velocities { None, After, Before };
std::string lammps(const std::vector<Atom>& all, Velocities vel, size_t every = 0, const char* eol = "\n",
                   long long declared = -1) {
  std::ostringstream out, a, v;
  for (std::ostringstream* s : {&out, &a, &v}) s->precision(17);
  out << "title" << eol << eol << (declared < 0 ? static_cast<long long>(all.size()) : declared) << " atoms" << eol
      << "1 atom types" << eol << "0 10 xlo xhi" << eol << "-1 11 ylo yhi" << eol << "0 12 zlo zhi" << eol << eol;
  a << "Atoms # sphere" << eol << eol;
  v << "Velocities" << eol << eol;
  for (size_t k = 0; k < all.size(); ++k) {
    const double* d = all[k].d;
    if (every && k % every == every / 2) a << "# comment 1 1 1 1 1 1 1" << eol << eol;
    a << all[k].id << " 1 " << 2 * d[0] << " 2000 " << d[1] << " " << d[2] << " " << d[3] << (k % 3 ? " 0 0 0" : "")
      << eol;
    if (every && k % every == 1) v << "   # comment" << eol;
    v << all[k].id;
    for (int j = 4; j < 10; ++j) v << " " << d[j];
    v << eol;
  }
  const std::string coeffs = std::string("Pair Coeffs # none") + eol + eol + "1 1.0" + eol + eol;
  if (vel == Velocities::Before) return out.str() + v.str() + eol + coeffs + a.str();
  if (vel == Velocities::After) return out.str() + a.str() + eol + coeffs + v.str();
  return out.str() + a.str();
}

// The blocks of the ranks are the serial read's particles, each at the place in id order that
// is its run id, each block in file order.
void expect_same_as_serial(const Comm& world, Read read, const std::string& path) {
  SCOPED_TRACE(path + " on " + std::to_string(world.size()) + " ranks");
  const ParticleSet whole = read(path, Comm(MPI_COMM_SELF));
  const ParticleSet mine = read(path, world);
  EXPECT_EQ(whole.first, 0);
  EXPECT_EQ(mine.total, whole.total);
  EXPECT_EQ(mine.box, whole.box);
  const auto n = static_cast<std::int64_t>(mine.particles.size());
  EXPECT_EQ(mine.first, world.exscan(n));
  EXPECT_EQ(world.sum(n), whole.total);
  std::vector<ParticleRecord> by_id = whole.particles;
  std::sort(by_id.begin(), by_id.end(), [](auto& a, auto& b) { return a.id < b.id; });
  std::map<GlobalId, size_t> file_order;
  for (size_t k = 0; k < whole.particles.size(); ++k) file_order[whole.particles[k].id] = k;
  std::vector<ParticleRecord> block = mine.particles;
  for (size_t k = 1; k < block.size(); ++k) EXPECT_LT(file_order[block[k - 1].id], file_order[block[k].id]);
  std::sort(block.begin(), block.end(), [](auto& a, auto& b) { return a.id < b.id; });
  for (size_t j = 0; j < block.size(); ++j) {
    const ParticleRecord &p = block[j], &q = by_id.at(static_cast<size_t>(mine.first) + j);
    EXPECT_EQ(p.id, q.id);
    EXPECT_EQ(p.radius, q.radius);
    EXPECT_EQ(p.density, q.density);
    EXPECT_EQ(p.x, q.x);
    EXPECT_EQ(p.v, q.v);
    EXPECT_EQ(p.w, q.w);
  }
}

std::string error_of(Read read, const std::string& path, const Comm& comm) {
  try {
    read(path, comm);
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), pardem::kExitCheckpoint) << e.what();
    return e.what();
  }
  ADD_FAILURE() << path << " was read without an error";
  return "";
}

// The same message on every rank as on one; `line_and_what` (if given) is the expected one.
void expect_same_error(const Comm& world, Read read, const std::string& path, const std::string& line_and_what = "") {
  const std::string serial = error_of(read, path, Comm(MPI_COMM_SELF));
  if (!line_and_what.empty()) {
    EXPECT_EQ(serial, path + ":" + line_and_what);
  }
  EXPECT_EQ(error_of(read, path, world), serial) << "on " << world.size() << " ranks";
}

TEST_F(ParallelRead, CsvBlocksAreTheSerialReadsParticles) {
  const auto all = atoms(1, 700);
  expect_same_as_serial(world_, read_particle_csv, write("plain.csv", csv(all)));
  expect_same_as_serial(world_, read_particle_csv, write("comments.csv", csv(all, 9)));
  expect_same_as_serial(world_, read_particle_file, write("crlf.csv", csv(all, 5, "\r\n")));
  expect_same_as_serial(world_, read_particle_csv, write("few.csv", csv(atoms(2, 4))));  // (ranks without lines)
  expect_same_as_serial(world_, read_particle_csv, fixture("particles.csv"));
}

TEST_F(ParallelRead, LammpsBlocksAreTheSerialReadsParticles) {
  const auto all = atoms(3, 600);
  expect_same_as_serial(world_, read_lammps_data, write("after.data", lammps(all, Velocities::After)));
  expect_same_as_serial(world_, read_lammps_data, write("before.data", lammps(all, Velocities::Before, 7)));
  expect_same_as_serial(world_, read_lammps_data, write("none.data", lammps(all, Velocities::None, 11)));
  expect_same_as_serial(world_, read_particle_file, write("crlf.lmp", lammps(all, Velocities::After, 4, "\r\n")));
  expect_same_as_serial(world_, read_lammps_data, write("few.data", lammps(atoms(4, 3), Velocities::Before, 2)));
  for (const char* name : {"hand.lmp", "lmp_sphere.data", "lmp_sphere_shifted.data"})
    expect_same_as_serial(world_, read_lammps_data, fixture(name));
}

// Each fixture of test_particle_files.cpp's mistakes, and mistakes far into a longer file (in
// another rank's range than the line they refer to).
TEST_F(ParallelRead, EachMistakeIsTheSerialReadsOnAnyNumberOfRanks) {
  for (const auto& entry : fs::directory_iterator(fixture("")))
    if (entry.path().filename().string().rfind("bad_", 0) == 0)
      expect_same_error(world_, read_lammps_data, entry.path().string());
  for (const char* name : {"empty.data", "notes.txt", "particles.csv"})
    expect_same_error(world_, read_lammps_data, fixture(name));
  const auto all = atoms(5, 400);
  const std::string good = lammps(all, Velocities::After);
  auto edit = [&](std::string text, const std::string& from, const std::string& to, bool last = false) {
    const auto at = last ? text.rfind(from) : text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return text.replace(at, from.size(), to);
  };
  const std::string id3 = "\n3 1 ", first_velocity = "\nVelocities\n\n" + std::to_string(all[0].id) + " ";
  expect_same_error(world_, read_lammps_data,
                    write("dup.data", edit(good, "\n3 1 ", "\n" + std::to_string(all[390].id) + " 1 ")));
  expect_same_error(world_, read_lammps_data,
                    write("ghost.data", edit(good, first_velocity, "\nVelocities\n\n99999 ")));
  expect_same_error(world_, read_lammps_data,
                    write("twice.data", edit(good, "\n" + std::to_string(all[399].id) + " ",
                                             "\n" + std::to_string(all[0].id) + " ", true)));
  expect_same_error(world_, read_lammps_data, write("more.data", lammps(all, Velocities::After, 0, "\n", 399)),
                    "410: more atoms than the header (line 3) declares (399)");
  expect_same_error(world_, read_lammps_data, write("fewer.data", lammps(all, Velocities::Before, 0, "\n", 401)));
  expect_same_error(world_, read_lammps_data,
                    write("short.data", lammps(all, Velocities::After).substr(0, good.size() - 200)));
  expect_same_error(world_, read_lammps_data, write("masses.data", good + "\nMasses\n\n1 1\n"));
  expect_same_error(world_, read_lammps_data, write("atoms2.data", good + "\nAtoms\n\n"));
  expect_same_error(world_, read_lammps_data,
                    write("late.data", edit(edit(good, " 2000 ", " 2000x ", true), id3, "\n3 1 x ")));
  expect_same_error(world_, read_lammps_data,
                    write("bin.data", edit(good, " 2000 ",
                                           std::string(" 20\0"
                                                       "00 ",
                                                       6),
                                           true)));
  expect_same_error(world_, read_lammps_data,
                    write("long.data", edit(good, " 2000 ", " " + std::string(70000, '2') + " ", true)));
}

TEST_F(ParallelRead, CsvMistakesAreTheSerialReadsOnAnyNumberOfRanks) {
  const auto all = atoms(6, 2000);
  std::string text = csv(all);
  // Two repetitions: line 1500 repeats line 8's id, the last line (2004) line 5's; the first in
  // the file is reported.
  std::vector<Atom> dup = all;
  dup[1495].id = dup[3].id;
  dup.back().id = dup[0].id;
  expect_same_error(world_, read_particle_csv, write("dup.csv", csv(dup)),
                    "1500: id " + std::to_string(all[3].id) + " appears twice");
  std::vector<Atom> late = all;
  late[1800].d[0] = -1;
  late[1200].d[0] = 0;
  expect_same_error(world_, read_particle_csv, write("radius.csv", csv(late)), "1205: column 'radius': must be > 0");
  expect_same_error(world_, read_particle_csv, write("cells.csv", text + "1,2,3\n"),
                    "2005: 3 values, the header has 11 columns");
  expect_same_error(world_, read_particle_csv, write("box.csv", text + "# box 1 -1 1\n"));
  const std::string body = text.substr(text.find("id,"));
  expect_same_error(world_, read_particle_csv, write("nobox.csv", body.substr(0, body.find("# box")) + "\n"),
                    "2002: no '# box Lx Ly Lz' line");
  expect_same_error(world_, read_particle_csv, write("empty.csv", "# box 1 1 1\n\nid,radius,x,y,z\n\n# nothing\n"));
  expect_same_error(world_, read_particle_csv, write("bin.csv", text.substr(0, 40000) + '\x01' + text.substr(40000)));
  expect_same_error(world_, read_particle_csv,
                    write("long.csv", text.substr(0, 60000) + std::string(70000, '1') + text.substr(60000)));
}

// While a file is read a rank holds its share of the lines and what the sort sends it: about
// twice its share of the records (LAMMPS: atoms and velocities alike, L = 2 N lines). Byte ranges
// balance bytes, not lines: here an Atoms line is shorter than a Velocities line, so the rank
// whose range is all atoms has more lines than L / P (about 15 % more on 3 ranks).
TEST_F(ParallelRead, NoRankHoldsMuchMoreThanTwiceItsShare) {
  const auto all = atoms(7, 20000);
  const double n = 20000.0 / world_.size();
  const ParticleSet c = read_particle_csv(write("big.csv", csv(all, 50)), world_);
  const ParticleSet l = read_lammps_data(write("big.data", lammps(all, Velocities::After, 50)), world_);
  const ParticleSet b = read_lammps_data(write("big-before.data", lammps(all, Velocities::Before, 50)), world_);
  const ParticleSet o = read_lammps_data(write("big-none.data", lammps(all, Velocities::None)), world_);
  std::printf(
      "rank %d of %d: held %lld (CSV), %lld %lld (LAMMPS, velocities after and before), %lld (none), "
      "N/P = %.0f\n",
      world_.rank(), world_.size(), (long long)c.held, (long long)l.held, (long long)b.held, (long long)o.held, n);
  EXPECT_LE(c.held, 2.1 * n + 16);
  EXPECT_LE(o.held, 2.1 * n + 16);
  EXPECT_LE(l.held, 2.25 * 2 * n + 16);
  EXPECT_LE(b.held, 2.25 * 2 * n + 16);
}

}  // namespace
