#pragma once
// Particle files brought in as a starting state.
// CSV: a line "# box Lx Ly Lz", a header naming the columns, then one particle per line:
//   id,radius,x,y,z            required (id: unique non-negative integer)
//   vx,vy,vz  wx,wy,wz          optional velocity and angular velocity
// Positions are wrapped into the box. Errors name the file, the line and the column.
#include <string>
#include <vector>

#include "pardem/core/types.hpp"

namespace pardem::io {

struct ParticleRecord {
  GlobalId id = 0;
  double radius = 0;
  Vec3 x = Vec3::Zero(), v = Vec3::Zero(), w = Vec3::Zero();
};

struct ParticleSet {
  Vec3 box = Vec3::Zero();
  std::vector<ParticleRecord> particles;
};

// Throws Error(kExitCheckpoint) on a malformed file.
ParticleSet read_particle_csv(const std::string& path);
// Writes the same format (17 significant digits: read back, positions are exact to the last bit
// of a double), rows in the order given.
void write_particle_csv(const std::string& path, const ParticleSet& set);

}  // namespace pardem::io
