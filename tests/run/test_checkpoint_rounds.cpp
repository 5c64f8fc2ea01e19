// Checkpoints written round by round (io::write_checkpoint over windows of ids, the engine's
// RowSource): a file written in rounds of a few ids (PARDEM_TEST_CHECKPOINT_WINDOW, many rounds,
// fewer ids than ranks in some) is byte for byte the file written in one round, with and without
// rolling and torsion springs, on any rank count (but for HDF5's modification times); and a run restarted from one
// continues bit for bit, to the same final checkpoint file.
#include <gtest/gtest.h>

#include <dirent.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>

#include "../support/scenes.hpp"

using namespace pardem;

namespace {

std::string job_text(const std::string& dir, bool rolling) {
  std::ostringstream s;
  s << "[job]\nname = \"rounds\"\noutput = \"" << dir << "/unused\"\n"
    << "[particles]\ncount = 400\nradius_mean = 1.0\npolydispersity = 1.5\ndensity = 2000.0\nseed = 5\n"
    << test::paper_law(0.3)
    << (rolling ? "rolling_stiffness = 2.0e4\nrolling_damping = 20.0\nrolling_friction = 0.1\n"
                  "torsion_stiffness = 1.0e4\ntorsion_damping = 10.0\ntorsion_friction = 0.05\n"
                : "")
    << "[damping]\ntranslational = 100\nrotational = 20\n"
    << "[time]\ndt_over_tc = 0.02\n[neighbors]\nskin = 0.2\n"
    << "[output]\nevery = 100\nprogress_seconds = 0\n"
    << "[checkpoint]\nevery_steps = 211\nkeep = 1000\n"
    << "[[phase]]\nname = \"gas\"\nkind = \"gas\"\nvolume_fraction = 0.3\nvelocity = 0.1\nduration = 2.0\n"
    << "[[phase]]\nname = \"compress\"\nkind = \"isotropic\"\nvolume_fraction = 0.64\nduration = 12.0\n"
    << "[[phase]]\nname = \"load\"\nkind = \"deform\"\ndirection = [0.0, 0.0, 1.0]\nstrain_amplitude = 0.05\n"
    << "period = 100.0\ntau_end = 0.05\n";
  return s.str();
}

RunOptions options(const std::string& out, const std::string& restart = "") {
  RunOptions o;
  o.quiet = true;
  o.output_dir = out;
  o.restart = restart;
  return o;
}

// Checkpoints are written in rounds of `window` ids (0: the default, one round at this size).
void set_window(int window) {
  if (window > 0)
    setenv("PARDEM_TEST_CHECKPOINT_WINDOW", std::to_string(window).c_str(), 1);
  else
    unsetenv("PARDEM_TEST_CHECKPOINT_WINDOW");
}

std::vector<std::string> checkpoints(const std::string& dir) {
  std::vector<std::string> names;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) {
      const std::string n = e->d_name;
      if (n.rfind("checkpoint-", 0) == 0 && n.size() > 3 && n.substr(n.size() - 3) == ".h5") names.push_back(n);
    }
    closedir(d);
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

// HDF5 stores each dataset's modification time (object header message 0x12: type 0x0012, size 8,
// flags, 3 reserved, version 1, 3 reserved, 4-byte seconds): two writes of one state differ there,
// whatever writes them. True if the files are the same bytes elsewhere.
bool in_mtime(const std::string& f, size_t p) {
  for (size_t q = p >= 15 ? p - 15 : 0; q + 12 <= p; ++q)
    if (f.compare(q, 4, std::string("\x12\x00\x08\x00", 4)) == 0 && f[q + 8] == 1) return true;
  return false;
}
bool same_file(const std::string& a, const std::string& b) {
  const std::string x = bytes(a), y = bytes(b);
  if (x.size() != y.size() || x.empty()) return false;
  for (size_t p = 0; p < x.size(); ++p)
    if (x[p] != y[p] && !(in_mtime(x, p) && in_mtime(y, p))) return false;
  return true;
}

bool same_state(const std::vector<ParticleState>& x, const std::vector<ParticleState>& y) {
  if (x.size() != y.size()) return false;
  for (size_t q = 0; q < x.size(); ++q)
    if (std::memcmp(&x[q], &y[q], sizeof(ParticleState)) != 0) return false;
  return true;
}

void check_rounds(bool rolling) {
  Comm world;
  const std::string dir = test::scratch_dir(rolling ? "rounds-rolling" : "rounds-plain");
  const std::string job = dir + "/rounds.toml";
  test::write_file(job, job_text(dir, rolling));
  // The same run twice: its checkpoints in one round, then in rounds of 7 ids.
  std::vector<ParticleState> reference;
  {
    set_window(0);
    Simulation sim(world, pardem::load_job(job), options(dir + "/one"));
    sim.run();
    reference = sim.gather_state();
  }
  {
    set_window(7);
    Simulation sim(world, pardem::load_job(job), options(dir + "/rounds"));
    sim.run();
    const auto state = sim.gather_state();
    EXPECT_TRUE(!world.root() || same_state(state, reference));
    // ... and its final state in windows of 1 and 3 ids (fewer than the ranks), and in one round.
    const size_t end = sim.job().phases.size();
    for (int w : {1, 3, 0}) {
      set_window(w);
      sim.write_checkpoint(dir + "/window" + std::to_string(w) + ".h5", end, 0);
    }
  }
  set_window(0);
  const auto names = checkpoints(dir + "/one");
  if (world.root()) {
    EXPECT_GE(names.size(), 6u);
    EXPECT_EQ(checkpoints(dir + "/rounds"), names);
    for (const std::string& n : names)
      EXPECT_TRUE(same_file(dir + "/one/" + n, dir + "/rounds/" + n)) << n << " on " << world.size() << " ranks";
    for (int w : {1, 3})
      EXPECT_TRUE(same_file(dir + "/window" + std::to_string(w) + ".h5", dir + "/window0.h5")) << "window " << w;
  }
  ASSERT_GE(names.size(), 3u);
  // A restart from a checkpoint of the middle written in rounds (its own in rounds of 5).
  const std::string from = names[names.size() / 2];
  if (world.root()) {
    ASSERT_EQ(std::system(("rm -rf " + dir + "/restart && cp -r " + dir + "/rounds " + dir + "/restart").c_str()), 0);
  }
  world.barrier();
  set_window(5);
  std::vector<ParticleState> continued;
  {
    Simulation sim(world, pardem::load_job(job), options(dir + "/restart", dir + "/restart/" + from));
    sim.run();
    continued = sim.gather_state();
  }
  set_window(0);
  if (!world.root()) return;
  EXPECT_TRUE(same_state(continued, reference)) << "restart from " << from;
  EXPECT_TRUE(same_file(dir + "/restart/checkpoint-load.h5", dir + "/one/checkpoint-load.h5"))
      << "the restart's final checkpoint";
}

}  // namespace

TEST(CheckpointRounds, FileDoesNotDependOnTheWindowAndRestarts) { check_rounds(false); }

TEST(CheckpointRounds, WithRollingAndTorsionSprings) { check_rounds(true); }
