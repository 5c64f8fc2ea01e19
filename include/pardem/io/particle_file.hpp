#pragma once
// Particle files brought in as a starting state.
// CSV: a line "# box Lx Ly Lz", a header naming the columns, then one particle per line:
//   id,radius,x,y,z            required (id: unique non-negative integer)
//   vx,vy,vz  wx,wy,wz          optional velocity and angular velocity
// LAMMPS data file, atom_style sphere (as `write_data` writes it): see read_lammps_data().
// Positions are kept as read (the run wraps them into the periodic box). Errors are
// Error(kExitCheckpoint) with the message "<file>:<line>: <what is wrong>", naming the column.
#include <cstdint>
#include <string>
#include <vector>

#include "pardem/core/types.hpp"
#include "pardem/parallel/comm.hpp"

namespace pardem::io {

struct ParticleRecord {
  GlobalId id = 0;
  double radius = 0;
  double density = 0;  // 0: not given (CSV); LAMMPS data files give one per atom
  Vec3 x = Vec3::Zero(), v = Vec3::Zero(), w = Vec3::Zero();
};

struct ParticleSet {
  Vec3 box = Vec3::Zero();
  // This rank's block of the particles in increasing id order (all of them on one rank), the
  // block's records in file order: their places in id order (the ids the run gives them) are
  // first .. first + size - 1.
  std::vector<ParticleRecord> particles;
  std::int64_t first = 0;
  std::int64_t total = 0;  // particles in the file
  std::int64_t held = 0;   // the most particle and velocity records this rank held at once
};

// A file is read by all ranks of `comm` together (MPI must be initialised; the default, one
// process, reads it alone). What precedes the particles (the CSV header, the LAMMPS title and
// header) every rank streams; of the rest each rank reads the lines that start in its 1/P of
// the bytes. The records are then sorted by id across the ranks (a sample sort, id_sort.hpp),
// which finds a repeated id and gives each rank a contiguous block of the id order. A rank holds
// its share of the lines plus, while the sort runs, what it receives: transiently about twice
// its share, 2 N / P records (LAMMPS: particles and velocities together; byte ranges balance
// bytes, so where lines differ in length a rank may have some 10-20 % more lines), one line
// buffer and at most 2^18 id samples; ParticleSet::held says how many records it was. Lines are read through a bounded
// buffer (LineReader, input_file.hpp): a line over 64 KiB or a control byte refuses the file.
// The message of an error is the one a reader going through the file alone would give (its
// first bad line; for whole-file checks the first offending line), the same on every rank.
// Throws Error(kExitCheckpoint) on a malformed file.
ParticleSet read_particle_csv(const std::string& path, const Comm& comm = Comm(MPI_COMM_SELF));
// Writes the same format (17 significant digits: read back, positions are exact to the last bit
// of a double), rows in the order given. Densities are not written.
void write_particle_csv(const std::string& path, const ParticleSet& set);

// LAMMPS data file with atom_style sphere. The first line is a title (ignored), '#' starts a
// comment. Header: "N atoms", "M atom types", "xlo xhi", "ylo yhi", "zlo zhi" are required; a
// "xy xz yz" line must be all zero (no triclinic boxes); other counts are accepted only when 0
// for topology (bonds, angles, dihedrals, impropers) and bodies (ellipsoids, lines, triangles,
// bodies). Sections: "Atoms" or "Atoms # sphere" with lines "id type diameter density x y z
// [ix iy iz]", optional "Velocities" with "id vx vy vz wx wy wz" (one per atom, matched by id);
// "... Coeffs" sections are skipped, a Masses section is an error (as in LAMMPS for sphere).
// box = hi - lo and positions are shifted by -lo so that the box starts at 0; image flags are
// ignored. radius = diameter / 2; density is kept. Ids are the LAMMPS ids (positive integers),
// unchanged: the caller maps them.
ParticleSet read_lammps_data(const std::string& path, const Comm& comm = Comm(MPI_COMM_SELF));
// Writes atom_style sphere with a Velocities section, box 0..L, one atom type, image flags 0,
// 17 significant digits (read back, every value is exact to the last bit). Each atom's density
// is its record's density if > 0, else `density` (which must then be > 0). LAMMPS ids must be
// >= 1: the ids are written as in the set if none is 0, otherwise every id is written plus 1
// (which keeps them unique and in the same order).
void write_lammps_data(const std::string& path, const ParticleSet& set, double density);

// Reads a starting state by its format: ".csv" -> read_particle_csv; ".data", ".lmp",
// ".lammps", or any file whose first line after the title (blank and comment lines aside) is
// "<int> atoms" -> read_lammps_data.
// An HDF5 file (a checkpoint: read by the checkpoint reader) and anything else are errors
// (kExitCheckpoint) naming the supported formats, and so is a path that is no regular file.
ParticleSet read_particle_file(const std::string& path, const Comm& comm = Comm(MPI_COMM_SELF));

}  // namespace pardem::io
