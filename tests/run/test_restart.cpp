// Restart exactness: a run continued from one of its checkpoints ends in the same state, bit for
// bit, as the uninterrupted run, and continues its time series with identical rows (contact
// classes, stress...) - on the same rank count and on more ranks than wrote the checkpoint
// (1 -> 1, 1 -> 2, 1 -> 3 and 2 -> 4 under np 1, 2, 3, 4), from checkpoints in the middle of
// phases, at the relax/loading boundary (tau = 0) and at the loading/unloading boundary (tau = 0.5),
// with the contact records sent to their owners in one round or in many.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <dirent.h>
#include <algorithm>
#include <cstring>

#include "../support/scenes.hpp"

using namespace pardem;

namespace {

std::string job_text(const std::string& dir) {
  std::ostringstream s;
  s << "[job]\nname = \"restart\"\noutput = \"" << dir << "/unused\"\n"
    << "[particles]\ncount = 500\nradius_mean = 1.0\npolydispersity = 1.5\ndensity = 2000.0\nseed = 21\n"
    << test::paper_law(0.1) << "[damping]\ntranslational = 100\nrotational = 20\n"
    << "[time]\ndt_over_tc = 0.02\n[neighbors]\nskin = 0.1\n"
    << "[output]\nevery = 100\npolar_tau = [0.0, 0.25, 0.5, 0.75, 1.0]\nprogress_seconds = 0\n"
    << "[checkpoint]\nevery_steps = 997\nkeep = 1000\n"
    << "[[phase]]\nname = \"gas\"\nkind = \"gas\"\nvolume_fraction = 0.3\nvelocity = 0.1\nduration = 3.0\n"
    << "[[phase]]\nname = \"compress\"\nkind = \"isotropic\"\nvolume_fraction = 0.64\nduration = 12.0\n"
    << "[[phase]]\nname = \"relax\"\nkind = \"relax\"\nduration = 5.0\n"
    << "[[phase]]\nname = \"load\"\nkind = \"deform\"\nvolume_fraction_max = 0.72\nperiod = 40.0\ntau_end = 0.5\n"
    << "[[phase]]\nname = \"unload\"\nkind = \"deform\"\nvolume_fraction_max = 0.72\nperiod = 40.0\n"
    << "tau_begin = 0.5\ntau_end = 1.0\n";
  return s.str();
}

RunOptions options(const std::string& out, const std::string& restart = "") {
  RunOptions o;
  o.quiet = true;
  o.output_dir = out;
  o.restart = restart;
  return o;
}

std::vector<ParticleState> run(MPI_Comm c, const std::string& job, const std::string& out,
                               const std::string& restart = "") {
  Comm comm(c);
  Simulation sim(comm, pardem::load_job(job), options(out, restart));
  sim.run();
  return sim.gather_state();
}

std::vector<std::string> periodic_checkpoints(const std::string& dir) {
  std::vector<std::string> names;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) {
      const std::string n = e->d_name;
      if (n.rfind("checkpoint-step", 0) == 0) names.push_back(n);
    }
    closedir(d);
  }
  std::sort(names.begin(), names.end());
  return names;
}

// Every dataset of the file's root and of /polar/*, as bytes, by name.
void collect(hid_t g, const std::string& prefix, std::vector<std::pair<std::string, std::vector<char>>>& out) {
  H5G_info_t info;
  H5Gget_info(g, &info);
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    char name[256] = {0};
    H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, name, sizeof name, H5P_DEFAULT);
    H5O_info_t oi;
    H5Oget_info_by_name(g, name, &oi, H5P_DEFAULT);
    if (oi.type == H5O_TYPE_GROUP) {
      hid_t sub = H5Gopen2(g, name, H5P_DEFAULT);
      collect(sub, prefix + name + "/", out);
      H5Gclose(sub);
      continue;
    }
    hid_t d = H5Dopen2(g, name, H5P_DEFAULT);
    hid_t type = H5Dget_type(d), space = H5Dget_space(d);
    std::vector<char> bytes(static_cast<size_t>(H5Sget_simple_extent_npoints(space)) * H5Tget_size(type));
    H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
    out.emplace_back(prefix + name, std::move(bytes));
    H5Tclose(type);
    H5Sclose(space);
    H5Dclose(d);
  }
}

std::vector<std::pair<std::string, std::vector<char>>> time_series(const std::string& path) {
  std::vector<std::pair<std::string, std::vector<char>>> out;
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return out;
  collect(f, "", out);
  H5Fclose(f);
  return out;
}

}  // namespace

TEST(Restart, ContinuesBitwiseOnAnyRankCount) {
  Comm world;
  const std::string dir = test::scratch_dir("restart");
  const std::string job = dir + "/restart.toml";
  test::write_file(job, job_text(dir));
  // The uninterrupted run, with its checkpoints, on half the ranks (at least one).
  const int writers = std::max(1, world.size() / 2);
  MPI_Comm half;
  MPI_Comm_split(MPI_COMM_WORLD, world.rank() < writers ? 0 : 1, world.rank(), &half);
  std::vector<ParticleState> reference;
  if (world.rank() < writers) reference = run(half, job, dir + "/full");
  MPI_Comm_free(&half);
  world.barrier();

  std::vector<std::string> points;
  const auto periodic = periodic_checkpoints(dir + "/full");
  ASSERT_GE(periodic.size(), 5u);
  // ... and the two phase boundaries of the loading: relax -> load (the polar distribution at
  // tau = 0 is measured after that checkpoint, at its step) and load -> unload (tau = 0.5).
  points = {periodic.front(), periodic[periodic.size() / 2], periodic.back(), "checkpoint-relax.h5",
            "checkpoint-load.h5"};
  const auto full_series = world.root() ? time_series(dir + "/full/timeseries.h5") : decltype(time_series("")){};
  for (size_t k = 0; k < points.size(); ++k) {
    const std::string out = dir + "/restart" + std::to_string(k);
    if (world.root()) {  // the restart continues in (a copy of) the run's directory
      ASSERT_EQ(std::system(("rm -rf " + out + " && cp -r " + dir + "/full " + out).c_str()), 0);
    }
    world.barrier();
    // Every other restart sends the checkpoint's contact records to their owners in rounds of 7
    // (engine_rows.cpp; 2^18 in a run): many rounds, more on some ranks than on others.
    if (k % 2 == 1) setenv("PARDEM_TEST_RECORD_ROUND", "7", 1);
    const auto continued = run(MPI_COMM_WORLD, job, out, out + "/" + points[k]);
    unsetenv("PARDEM_TEST_RECORD_ROUND");
    if (!world.root()) continue;
    // (EXPECT and continue, not ASSERT: the root leaving the loop would hang the other ranks in
    // the next restart's collectives.)
    EXPECT_EQ(continued.size(), reference.size()) << points[k];
    if (continued.size() != reference.size()) continue;
    size_t differ = 0;
    for (size_t q = 0; q < reference.size(); ++q)
      differ += std::memcmp(&continued[q], &reference[q], sizeof(ParticleState)) != 0;
    EXPECT_EQ(differ, 0u) << "restart from " << points[k] << " on " << world.size() << " ranks";
    const auto series = time_series(out + "/timeseries.h5");
    EXPECT_EQ(series.size(), full_series.size()) << "time series datasets after restart from " << points[k];
    if (series.size() != full_series.size()) continue;
    for (size_t d = 0; d < series.size(); ++d) {
      EXPECT_EQ(series[d].first, full_series[d].first);
      EXPECT_TRUE(series[d].second == full_series[d].second)
          << "time series dataset " << series[d].first << " after restart from " << points[k];
    }
  }
  // A restart into another folder, twice from the same checkpoint: the second finds the time
  // series the first began, with no row before the checkpoint's step, and writes it again.
  for (int twice = 0; twice < 2; ++twice) {
    const auto again = run(MPI_COMM_WORLD, job, dir + "/elsewhere", dir + "/full/checkpoint-relax.h5");
    if (!world.root()) continue;
    EXPECT_EQ(again.size(), reference.size());
    if (again.size() != reference.size()) continue;
    size_t differ = 0;
    for (size_t q = 0; q < reference.size(); ++q)
      differ += std::memcmp(&again[q], &reference[q], sizeof(ParticleState)) != 0;
    EXPECT_EQ(differ, 0u) << "restart " << twice + 1 << " into another folder";
  }
}
