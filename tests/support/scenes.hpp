#pragma once
// Helpers for tests: real TOML job files and CSV particle files written to a scratch directory,
// loaded by the real parser, run by the real engine.
#include <mpi.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "pardem/run/phase_kind.hpp"
#include "pardem/core/random.hpp"
#include "pardem/io/job.hpp"
#include "pardem/io/particle_file.hpp"
#include "pardem/run/simulation.hpp"

namespace pardem::test {

// A scratch directory shared by the ranks of one test run (rank 0 picks the name).
inline std::string scratch_dir(const std::string& tag, MPI_Comm comm = MPI_COMM_WORLD) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  char name[256] = {0};
  if (rank == 0) {
    std::snprintf(name, sizeof name, "%s/scratch-%s-%d", PARDEM_BINARY_DIR, tag.c_str(), static_cast<int>(getpid()));
    std::string cmd = std::string("mkdir -p ") + name;
    if (std::system(cmd.c_str()) != 0) name[0] = 0;
  }
  MPI_Bcast(name, sizeof name, MPI_CHAR, 0, comm);
  return name;
}

inline void write_file(const std::string& path, const std::string& text, MPI_Comm comm = MPI_COMM_WORLD) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  if (rank == 0) std::ofstream(path) << text;
  MPI_Barrier(comm);
}

// CSV text of particles in a box.
inline std::string particle_csv(const Vec3& box, const std::vector<io::ParticleRecord>& p) {
  std::ostringstream s;
  s.precision(17);
  s << "# box " << box[0] << " " << box[1] << " " << box[2] << "\n";
  s << "id,radius,x,y,z,vx,vy,vz,wx,wy,wz\n";
  for (const auto& r : p)
    s << r.id << "," << r.radius << "," << r.x[0] << "," << r.x[1] << "," << r.x[2] << "," << r.v[0] << "," << r.v[1]
      << "," << r.v[2] << "," << r.w[0] << "," << r.w[1] << "," << r.w[2] << "\n";
  return s.str();
}

// Contact law and time keys shared by the analytic tests: the paper's reduced units.
inline std::string paper_law(double mu = 0.1, double gamma_n = 100, double gamma_t = 20) {
  std::ostringstream s;
  s << "[contact]\nkn = 1.0e5\nkt = 2.0e4\ngamma_n = " << gamma_n << "\ngamma_t = " << gamma_t << "\nmu = " << mu
    << "\n";
  return s.str();
}

// A job starting from explicit particles. `body` holds the sections other than [job] and
// [particles] (contact, damping, time, neighbors, phases, ...).
inline io::Job particle_job(const std::string& dir, const std::string& name, const Vec3& box,
                            const std::vector<io::ParticleRecord>& p, const std::string& body,
                            const std::vector<std::string>& overrides = {}, MPI_Comm comm = MPI_COMM_WORLD) {
  const std::string csv = dir + "/" + name + ".csv";
  const std::string toml = dir + "/" + name + ".toml";
  write_file(csv, particle_csv(box, p), comm);
  std::ostringstream s;
  s << "[job]\nname = \"" << name << "\"\noutput = \"" << dir << "/" << name << "-out\"\n"
    << "[particles]\nstart_from = \"" << name << ".csv\"\ndensity = 2000.0\n"
    << body;
  write_file(toml, s.str(), comm);
  return pardem::load_job(toml, overrides);
}

inline RunOptions quiet_options() {
  RunOptions o;
  o.quiet = true;
  o.write_files = false;
  return o;
}

// Two particles (ids 0, 1) of radii a0, a1; 0 at c + d/2, 1 at c - d/2 (d = x_0 - x_1).
inline std::vector<io::ParticleRecord> pair_of(double a0, double a1, const Vec3& c, const Vec3& d,
                                               const Vec3& v0 = Vec3::Zero(), const Vec3& v1 = Vec3::Zero()) {
  io::ParticleRecord p0, p1;
  p0.id = 0;
  p0.radius = a0;
  p0.x = c + 0.5 * d;
  p0.v = v0;
  p1.id = 1;
  p1.radius = a1;
  p1.x = c - 0.5 * d;
  p1.v = v1;
  return {p0, p1};
}

// A simple cubic lattice of n^3 spheres of radius a and spacing d (< 2a: every neighbor pair
// overlaps by 2a - d), filling a periodic box of n d; random velocities of rms `speed` per
// component (zero total momentum) when speed > 0.
inline std::vector<io::ParticleRecord> cubic_lattice(int n, double a, double d, double speed = 0.0,
                                                     std::uint64_t seed = 1) {
  std::vector<io::ParticleRecord> p;
  Random rng(seed);
  Vec3 mean = Vec3::Zero();
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        io::ParticleRecord r;
        r.id = static_cast<GlobalId>(p.size());
        r.radius = a;
        r.x = Vec3((i + 0.5) * d, (j + 0.5) * d, (k + 0.5) * d);
        if (speed > 0) r.v = speed * Vec3(rng.normal(), rng.normal(), rng.normal());
        mean += r.v;
        p.push_back(r);
      }
  for (auto& r : p) r.v -= mean / static_cast<double>(p.size());
  return p;
}

// A face-centred cubic lattice of n^3 cells (4 n^3 spheres of radius a) whose nearest neighbors
// are d < 2a apart (12 overlapping contacts each): unlike the simple cubic lattice it has no
// floppy shear modes, so small vibrations never open a contact.
inline std::vector<io::ParticleRecord> fcc_lattice(int n, double a, double d, double speed, std::uint64_t seed = 1) {
  const double c = d * std::sqrt(2.0);  // cubic cell edge
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  std::vector<io::ParticleRecord> p;
  Random rng(seed);
  Vec3 mean = Vec3::Zero();
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        for (const auto& b : basis) {
          io::ParticleRecord r;
          r.id = static_cast<GlobalId>(p.size());
          r.radius = a;
          r.x = c * Vec3(i + b[0] + 0.25, j + b[1] + 0.25, k + b[2] + 0.25);
          r.v = speed * Vec3(rng.normal(), rng.normal(), rng.normal());
          mean += r.v;
          p.push_back(r);
        }
  for (auto& r : p) r.v -= mean / static_cast<double>(p.size());
  return p;
}

// Largest distance between the particles of two gathered states (by id).
inline double max_distance(const Box& box, const std::vector<ParticleState>& a, const std::vector<ParticleState>& b) {
  double m = 0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) m = std::max(m, box.separation(a[i].pos, b[i].pos).norm());
  return m;
}

// A particle's state from any rank (every rank gets it).
inline ParticleState state_of(const Simulation& sim, GlobalId id) {
  for (const auto& s : sim.gather_state())
    if (s.id == id) return s;
  return ParticleState{};
}

}  // namespace pardem::test
