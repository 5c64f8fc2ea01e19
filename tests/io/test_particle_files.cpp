// Particle files as a starting state: CSV and LAMMPS data (atom_style sphere) round trips exact to
// the last bit, files written by LAMMPS itself (tests/io/particles/lmp_sphere*.in made them), one
// fixture per kind of mistake with its file:line and reason, and the format dispatcher.
#include "pardem/io/particle_file.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "pardem/core/error.hpp"
#include "pardem/io/checkpoint.hpp"
#include "pardem/io/input_file.hpp"

namespace {

namespace fs = std::filesystem;
using pardem::Error;
using pardem::GlobalId;
using pardem::Vec3;
using namespace pardem::io;

std::string fixture(const std::string& name) { return std::string(PARDEM_SOURCE_DIR) + "/tests/io/particles/" + name; }

// The message of the Error a read throws (which must carry the particle-file exit status).
template <class Read>
std::string error_of(Read read, const std::string& file) {
  try {
    read(file, pardem::Comm(MPI_COMM_SELF));
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), pardem::kExitCheckpoint) << e.what();
    return e.what();
  }
  ADD_FAILURE() << file << " was read without an error";
  return "";
}

void expect_same(const ParticleSet& a, const ParticleSet& b, GlobalId id_shift = 0) {
  EXPECT_EQ(a.box, b.box);
  ASSERT_EQ(a.particles.size(), b.particles.size());
  for (size_t k = 0; k < a.particles.size(); ++k) {
    const auto &p = a.particles[k], &q = b.particles[k];
    SCOPED_TRACE("particle " + std::to_string(k));
    EXPECT_EQ(p.id + id_shift, q.id);
    EXPECT_EQ(p.radius, q.radius);
    EXPECT_EQ(p.density, q.density);
    EXPECT_EQ(p.x, q.x);
    EXPECT_EQ(p.v, q.v);
    EXPECT_EQ(p.w, q.w);
  }
}

// A fresh directory for written files, removed afterwards.
class ParticleFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("pardem-particle-files-" + std::to_string(getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& bytes) const {
    std::ofstream(file(name), std::ios::binary) << bytes;
    return file(name);
  }
  std::string copy(const std::string& from_fixture, const std::string& name) const {
    fs::copy_file(fixture(from_fixture), file(name));
    return file(name);
  }
  fs::path dir_;
};

// Doubles over many magnitudes with all 53 bits of mantissa in use.
ParticleSet random_set(std::uint64_t seed, size_t n) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto any = [&] { return (u(rng) - 0.5) * std::pow(10.0, std::floor(u(rng) * 12) - 6); };
  ParticleSet set;
  set.box = Vec3(7.3 + u(rng), 3.1 * u(rng) + 1, 12.0);
  for (size_t k = 0; k < n; ++k) {
    ParticleRecord r;
    r.id = static_cast<GlobalId>(3 * k + 2);  // not contiguous, not starting at 1
    r.radius = 0.1 + u(rng);
    r.density = k % 3 == 0 ? 0.0 : 1000 + 2000 * u(rng);  // 0: the writer's default applies
    for (int a = 0; a < 3; ++a) {
      r.x[a] = set.box[a] * u(rng);
      r.v[a] = any();
      r.w[a] = any();
    }
    set.particles.push_back(r);
  }
  return set;
}

// ------------------------------------------------------------------------------------------ CSV
TEST_F(ParticleFiles, CsvRoundTripIsExact) {
  const ParticleSet a = read_particle_csv(fixture("particles.csv"));
  ASSERT_EQ(a.particles.size(), 3u);
  EXPECT_EQ(a.particles[2].radius, 1.0 / 3.0);
  EXPECT_EQ(a.particles[0].x[2], 0.1 + 0.2);
  EXPECT_EQ(a.particles[0].density, 0.0);  // CSV has no density
  write_particle_csv(file("back.csv"), a);
  expect_same(a, read_particle_csv(file("back.csv")));
}

TEST_F(ParticleFiles, CsvToLammpsKeepsEverythingAndShiftsIdsFromZero) {
  const ParticleSet a = read_particle_csv(fixture("particles.csv"));  // ids 0, 1, 2
  write_lammps_data(file("from_csv.data"), a, 2650.0);
  ParticleSet b = read_lammps_data(file("from_csv.data"));
  for (const auto& r : b.particles) EXPECT_EQ(r.density, 2650.0);
  for (auto& r : b.particles) r.density = 0;
  expect_same(a, b, 1);
}

// --------------------------------------------------------------------------------- LAMMPS write
TEST_F(ParticleFiles, LammpsRoundTripIsExact) {
  ParticleSet a = random_set(20240611, 200);
  write_lammps_data(file("random.data"), a, 1500.0);
  const ParticleSet b = read_lammps_data(file("random.data"));
  for (auto& r : a.particles)
    if (r.density == 0) r.density = 1500.0;
  expect_same(a, b);  // no id was 0: ids are written as they are
}

TEST_F(ParticleFiles, LammpsIdsStartAtOne) {
  ParticleSet set = random_set(7, 3);
  set.particles[0].id = 5;
  set.particles[1].id = 0;
  set.particles[2].id = 9;
  write_lammps_data(file("zero.data"), set, 1000.0);
  const ParticleSet b = read_lammps_data(file("zero.data"));
  EXPECT_EQ(b.particles[0].id, 6u);
  EXPECT_EQ(b.particles[1].id, 1u);
  EXPECT_EQ(b.particles[2].id, 10u);
}

TEST_F(ParticleFiles, LammpsWriterNeedsADensity) {
  const ParticleSet set = random_set(8, 4);  // particle 0 has no density
  EXPECT_THROW(write_lammps_data(file("none.data"), set, 0.0), Error);
}

// ---------------------------------------------------------------------- files written by LAMMPS
TEST(LammpsData, ReadsAFileWrittenByLammps) {
  const ParticleSet s = read_lammps_data(fixture("lmp_sphere.data"));
  EXPECT_EQ(s.box, Vec3(10, 10, 10));
  ASSERT_EQ(s.particles.size(), 20u);
  Vec3 momentum = Vec3::Zero();
  for (size_t k = 0; k < s.particles.size(); ++k) {
    const auto& r = s.particles[k];
    EXPECT_EQ(r.id, k + 1);
    EXPECT_EQ(r.radius, 0.75);
    EXPECT_EQ(r.density, 2000.0);
    EXPECT_EQ(r.w, Vec3::Zero());
    EXPECT_TRUE((r.x.array() >= 0).all() && (r.x.array() < 10).all());
    momentum += r.v;
  }
  EXPECT_LT(momentum.norm(), 1e-15);  // velocity create removes the drift
  const auto& first = s.particles[0];
  EXPECT_EQ(first.x, Vec3(9.106523948305531, 3.347999171050265, 9.822067841804618));
  EXPECT_EQ(first.v, Vec3(-0.02883827675486841, -0.01734371180780754, 0.008438582156757482));
  EXPECT_EQ(s.particles[19].x, Vec3(2.111208137176562, 3.075161526480299, 4.2397755543886575));
}

TEST(LammpsData, ShiftsAFileWrittenByLammpsToTheOrigin) {
  const ParticleSet s = read_lammps_data(fixture("lmp_sphere_shifted.data"));
  const Vec3 lo(-3.5, 1.25, -10);
  EXPECT_EQ(s.box, Vec3(6.5, 11.25, 0) - lo);
  ASSERT_EQ(s.particles.size(), 12u);
  for (const auto& r : s.particles) {
    const bool big = r.id <= 8;
    EXPECT_EQ(r.radius, big ? 0.6 : 0.4);
    EXPECT_EQ(r.density, big ? 2500.0 : 1200.0);
    EXPECT_EQ(r.w, big ? Vec3(0.1, -0.2, 0.3) : Vec3(-1.5, 0.25, 2.0));
    EXPECT_TRUE((r.x.array() >= 0).all() && (r.x.array() < s.box.array()).all());
  }
  // Exactly the file's value minus lo; image flags (1 -1 2 on atom 3) do not move the atom.
  EXPECT_EQ(s.particles[0].x, Vec3(-0.30714709535573936, 3.5287683560879755, -0.7402392293979592) - lo);
  EXPECT_EQ(s.particles[2].x, Vec3(2.101672486216609, 8.55947584254177, -9.639514400455875) - lo);
  EXPECT_EQ(s.particles[11].v, Vec3(0.08310337512013583, -0.012593446131779122, 0.010112593395286229));
}

TEST_F(ParticleFiles, LammpsFileSurvivesWriteAndRead) {
  const ParticleSet a = read_lammps_data(fixture("lmp_sphere_shifted.data"));
  write_lammps_data(file("again.data"), a, 1.0);
  expect_same(a, read_lammps_data(file("again.data")));
}

TEST(LammpsData, ReadsAHandWrittenFile) {
  // Comments, no image flags on some lines, zero counts and tilts, a Coeffs section, velocities
  // in another order than the atoms.
  const ParticleSet s = read_lammps_data(fixture("hand.lmp"));
  const Vec3 lo(-1.5, 0.1, -7);
  EXPECT_EQ(s.box, Vec3(2.5, 3.1, -4) - lo);
  ASSERT_EQ(s.particles.size(), 3u);
  const auto &a = s.particles[0], &b = s.particles[1], &c = s.particles[2];
  EXPECT_EQ(a.id, 7u);
  EXPECT_EQ(b.id, 3u);
  EXPECT_EQ(c.id, 10u);
  EXPECT_EQ(a.radius, 0.25);
  EXPECT_EQ(b.radius, 0.125);
  EXPECT_EQ(c.radius, 0.05);
  EXPECT_EQ(b.density, 2500.5);
  EXPECT_EQ(a.x, Vec3(0.0, 1.0, -6.5) - lo);
  EXPECT_EQ(b.x, Vec3(2.4999999999999996, 0.1, -5.0) - lo);
  EXPECT_EQ(c.x, Vec3(-1.5, 3.0999999999999996, -4.0000000000000009) - lo);
  EXPECT_EQ(a.v, Vec3(-0.5, 0, 0.25));
  EXPECT_EQ(b.w, Vec3(-0.1, -0.2, -0.3));
  EXPECT_EQ(c.v, Vec3(1, 2, 3));
  EXPECT_EQ(c.w, Vec3(4, 5, 6));
}

// ----------------------------------------------------------------------------------- mistakes
TEST(LammpsData, EachMistakeNamesItsLineAndReason) {
  const std::pair<const char*, const char*> cases[] = {
      {"no_atoms_count", "10: the header has no 'atoms' line"},
      {"no_atom_types", "10: the header has no 'atom types' line"},
      {"no_box_z", "10: the header has no 'zlo zhi' line"},
      {"box_inverted", "7: ylo yhi: yhi must be greater than ylo"},
      {"triclinic", "9: triclinic boxes are not supported (xy xz yz must be 0)"},
      {"bonds", "5: 4 bonds: bonds are not supported (pardem-mpi reads atom_style sphere particles only)"},
      {"angles", "6: 2 angles: angles are not supported (pardem-mpi reads atom_style sphere particles only)"},
      {"unknown_header", "5: unknown header line '3 widgets'"},
      {"atomic_style", "10: the Atoms section is for atom_style 'atomic'; only atom_style sphere is supported"},
      {"masses", "10: a Masses section: atom_style sphere has no per-type masses (a file of another atom_style?)"},
      {"count_mismatch", "10: the Atoms section has 2 atoms, the header (line 3) declares 3"},
      {"too_many_atoms", "13: more atoms than the header (line 3) declares (1)"},
      {"duplicate_id", "13: id 1 appears twice (first on line 12)"},
      {"columns",
       "13: 9 columns; atom_style sphere has 7 (id type diameter density x y z) or 10 (with image flags ix iy iz)"},
      {"old_style_columns",
       "13: 5 columns; atom_style sphere has 7 (id type diameter density x y z) or 10 (with image flags ix iy iz)"},
      {"non_numeric_y", "13: column 'y': '5.0.1' is not a number"},
      {"non_numeric_id", "13: column 'id': 'two' is not an integer"},
      {"id_zero", "13: column 'id': 0 is out of range (LAMMPS ids are 1..4294967295)"},
      {"type_range", "13: column 'type': 2 is not in 1..1 (the header's atom types)"},
      {"diameter_zero", "13: column 'diameter': '0' must be > 0"},
      {"diameter_negative", "13: column 'diameter': '-1.5' must be > 0"},
      {"density_zero", "13: column 'density': '0' must be > 0"},
      {"velocity_unknown_id", "18: velocity for id 5, which is not in the Atoms section"},
      {"velocity_twice", "18: second velocity for id 1 (first on line 17)"},
      {"velocity_columns", "18: 4 columns; atom_style sphere velocities have 7 (id vx vy vz wx wy wz)"},
      {"velocity_count", "15: the Velocities section has 1 lines for 2 atoms (header line 3): one per atom is needed"},
      {"velocity_non_numeric", "18: column 'wy': 'nan?' is not a number"},
      {"no_atoms_section", "13: no Atoms section"},
      {"other_section",
       "15: section 'Ellipsoids' is not supported (atom_style sphere files have Atoms, Velocities and ... "
       "Coeffs sections)"},
      {"misspelt_section", "10: unknown section 'Atom'"},
      {"second_atoms", "15: a second Atoms section (the first is on line 10)"},
      {"title_only", "2: the header has no 'atoms' line (not a LAMMPS data file?)"},
  };
  for (const auto& [name, message] : cases) {
    const std::string file = fixture(std::string("bad_") + name + ".data");
    EXPECT_EQ(error_of(read_lammps_data, file), file + ":" + message);
  }
}

TEST_F(ParticleFiles, RefusesWhatIsNoLammpsDataFile) {
  const std::string csv = fixture("particles.csv");
  EXPECT_EQ(error_of(read_lammps_data, csv),
            csv +
                ":2: not a LAMMPS data file: expected a header line such as '20 atoms' after the title line, "
                "found 'id,radius,x,y,z,vx,vy,vz,wx,wy,wz'");
  const std::string notes = fixture("notes.txt");
  EXPECT_EQ(error_of(read_lammps_data, notes),
            notes +
                ":2: not a LAMMPS data file: expected a header line such as '20 atoms' after the title line, "
                "found 'that are not in any format'");
  const std::string empty = fixture("empty.data");
  EXPECT_EQ(error_of(read_lammps_data, empty), empty + ":1: empty file: not a LAMMPS data file");
  const std::string bin = write("image.data", std::string("\x7f"
                                                          "ELF\x02\x01\x01\0\0\0",
                                                          10));
  EXPECT_EQ(error_of(read_lammps_data, bin), bin + ":1: binary content: not a LAMMPS data file");
  const std::string h5 = write("state.data", std::string("\x89HDF\r\n\x1a\n\0\0\0\0", 12));
  EXPECT_EQ(error_of(read_lammps_data, h5), h5 + ":2: binary content: not a LAMMPS data file");
  EXPECT_EQ(error_of(read_lammps_data, file("missing.data")), file("missing.data") + ": cannot open particle file");
}

// ------------------------------------------------------------------------ bounds
// (Reading on many ranks, each a block of the id order: tests/io/test_parallel_read.cpp.)

// Devices, pipes and directories are refused before they are read (a FIFO without a writer
// would block the open, /dev/zero feed the reader without end).
TEST_F(ParticleFiles, OnlyRegularFilesAreRead) {
  const std::string fifo = file("pipe.csv");
  ASSERT_EQ(0, mkfifo(fifo.c_str(), 0600));
  const std::string dir = file("folder.csv");
  fs::create_directories(dir);
  const char* refused = ": cannot open particle file: ";
  for (const auto read : {read_particle_file, read_particle_csv, read_lammps_data}) {
    EXPECT_EQ(error_of(read, "/dev/zero"),
              std::string("/dev/zero") + refused + "is a character device, not a regular file");
    EXPECT_EQ(error_of(read, fifo), fifo + refused + "is a named pipe (FIFO), not a regular file");
    EXPECT_EQ(error_of(read, dir), dir + refused + "is a directory, not a regular file");
  }
  EXPECT_FALSE(is_hdf5_file(fifo));
  EXPECT_FALSE(is_hdf5_file("/dev/zero"));
}

// Lines are read through a bounded buffer: a file without line ends, or with binary bytes, is
// refused at its first line, whatever its size (here a sparse file of 256 MiB of zeros).
TEST_F(ParticleFiles, EndlessLinesAndBinaryContentAreRefusedAtOnce) {
  const std::string zeros = file("zeros.csv");
  std::ofstream(zeros) << "";
  fs::resize_file(zeros, std::uintmax_t{256} << 20);
  EXPECT_EQ(error_of(read_particle_file, zeros), zeros + ":1: binary content: not a CSV particle file");
  const std::string endless = write("endless.csv", std::string(LineReader::kMaxLine + 1, 'x'));
  EXPECT_EQ(error_of(read_particle_csv, endless),
            endless + ":1: a line longer than 65536 bytes: not a CSV particle file");
  const std::string long_data = write("long.data", "title\n" + std::string(70000, ' ') + "\n");
  EXPECT_EQ(error_of(read_lammps_data, long_data),
            long_data + ":2: a line longer than 65536 bytes: not a LAMMPS data file");
  std::mt19937_64 rng(34);
  std::string noise(1 << 20, '\0');
  for (auto& c : noise) c = static_cast<char>(rng());
  const std::string random = write("random.csv", noise);
  const std::string message = error_of(read_particle_file, random);
  EXPECT_EQ(message.rfind(random + ":", 0), 0u) << message;
}

// A LAMMPS header that declares more atoms than the file can hold is refused before any atom is
// read (the shortest atom line has 14 bytes).
TEST_F(ParticleFiles, LammpsHeaderMustFitTheFileSize) {
  const std::string lie = write("lie.data",
                                "title\n\n1000000000000 atoms\n1 atom types\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\n"
                                "Atoms # sphere\n\n1 1 1 1 0 0 0\n");
  EXPECT_EQ(error_of(read_lammps_data, lie),
            lie + ":3: 1000000000000 atoms need at least 14 bytes each, the file has " +
                std::to_string(fs::file_size(lie)) + " bytes: it is not what its header says (truncated?)");
}

// --------------------------------------------------------------------------------- dispatcher
TEST_F(ParticleFiles, DispatcherPicksTheReader) {
  expect_same(read_particle_file(fixture("particles.csv")), read_particle_csv(fixture("particles.csv")));
  const ParticleSet lmp = read_lammps_data(fixture("lmp_sphere.data"));
  expect_same(read_particle_file(fixture("lmp_sphere.data")), lmp);
  expect_same(read_particle_file(fixture("hand.lmp")), read_lammps_data(fixture("hand.lmp")));
  expect_same(read_particle_file(copy("lmp_sphere.data", "start.lammps")), lmp);
  expect_same(read_particle_file(copy("lmp_sphere.data", "START.LMP")), lmp);
  // By content: the title, then "20 atoms" (after blank and comment lines).
  expect_same(read_particle_file(copy("lmp_sphere.data", "start.txt")), lmp);
  expect_same(read_particle_file(copy("lmp_sphere.data", "start")), lmp);
  expect_same(read_particle_file(copy("hand.lmp", "hand.txt")), read_lammps_data(fixture("hand.lmp")));
  const std::string hashed = write("hashed", "# a title that looks like a comment\n2 atoms\n");
  EXPECT_EQ(error_of(read_particle_file, hashed), hashed + ":2: the header has no 'atom types' line");
  // The extension decides over the content.
  const std::string csv = copy("lmp_sphere.data", "lammps.csv");
  EXPECT_EQ(error_of(read_particle_file, csv), csv + ":1: header lacks column 'id'");
}

TEST_F(ParticleFiles, DispatcherRefusesHdf5AndUnknownFiles) {
  const std::string signature("\x89HDF\r\n\x1a\n\0\0\0\0", 12);
  for (const char* name : {"state.h5", "state.csv", "state.data", "state"}) {
    const std::string h5 = write(name, signature);
    EXPECT_EQ(error_of(read_particle_file, h5),
              h5 + " is an HDF5 file: pardem-mpi checkpoints are read by the checkpoint reader");
  }
  const std::string unknown =
      ": unknown particle file format; supported are CSV particle files (.csv) and LAMMPS data files with "
      "atom_style sphere (.data, .lmp, .lammps, or a title line followed by 'N atoms')";
  const std::string notes = fixture("notes.txt");
  EXPECT_EQ(error_of(read_particle_file, notes), notes + unknown);
  const std::string fake = write("fake.h5", "not really HDF5\n");
  EXPECT_EQ(error_of(read_particle_file, fake), fake + unknown);
  const std::string nothing = write("nothing", "");
  EXPECT_EQ(error_of(read_particle_file, nothing), nothing + unknown);
  EXPECT_EQ(error_of(read_particle_file, file("missing.csv")), file("missing.csv") + ": cannot open particle file");
}

}  // namespace
