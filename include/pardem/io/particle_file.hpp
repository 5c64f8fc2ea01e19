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

namespace pardem::io {

struct ParticleRecord {
  GlobalId id = 0;
  double radius = 0;
  double density = 0;  // 0: not given (CSV); LAMMPS data files give one per atom
  Vec3 x = Vec3::Zero(), v = Vec3::Zero(), w = Vec3::Zero();
};

struct ParticleSet {
  Vec3 box = Vec3::Zero();
  std::vector<ParticleRecord> particles;  // in file order (a reader's share: the particles it keeps)
  std::int64_t total = 0;                 // particles in the file
};

// Which particles a reader keeps: those whose place k in increasing id order (0..N-1, the id the
// run gives them) has k % size == rank. A share of a file is read in two passes: the first checks
// the whole file and notes each id and its line (8 bytes per particle), the second keeps the
// share; a rank holds its share, the ids (4 bytes per particle) and one line buffer. With size 1
// (the default) everything is kept in one pass. Lines are read through a bounded buffer
// (LineReader, input_file.hpp): a line over 64 KiB or a control byte refuses the file.
struct Share {
  int rank = 0, size = 1;
};

// Throws Error(kExitCheckpoint) on a malformed file.
ParticleSet read_particle_csv(const std::string& path, Share share = {});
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
ParticleSet read_lammps_data(const std::string& path, Share share = {});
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
ParticleSet read_particle_file(const std::string& path, Share share = {});

}  // namespace pardem::io
