// Checkpoint files: see include/pardem/io/checkpoint.hpp and docs/checkpoints.md for the schema.
#include "pardem/io/checkpoint.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "hdf5_util.hpp"
#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/parallel/redistribute.hpp"

namespace pardem::io {

namespace {

using h5::Handle;

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The columns of the particle rows, in the file.
struct ParticleColumns {
  std::vector<std::uint32_t> id;
  std::vector<std::uint64_t> pos, pos_ref, key;
  std::vector<double> radius, mass, inertia, v, w, f, t;
  void resize(size_t n) {
    id.resize(n); key.resize(n); radius.resize(n); mass.resize(n); inertia.resize(n);
    pos.resize(3 * n); pos_ref.resize(3 * n); v.resize(3 * n); w.resize(3 * n); f.resize(3 * n); t.resize(3 * n);
  }
};

void write_state(hid_t g, const RunState& s) {
  h5::write_attribute(g, "step", s.step);
  h5::write_attribute(g, "time", s.time);
  h5::write_attribute(g, "phase", s.phase);
  h5::write_attribute(g, "phase_step", s.phase_step);
  h5::write_attribute(g, "phase_name", s.phase_name);
  h5::write_attribute(g, "tau", s.tau);
  h5::write_attribute(g, "box", s.box.data(), 3);
  h5::write_attribute(g, "box_ref", s.box_ref.data(), 3);
  h5::write_attribute(g, "phase_box", s.phase_box.data(), 3);
  h5::write_attribute(g, "strain_reference", s.strain_reference.data(), 3);
  h5::write_attribute(g, "has_strain_reference", static_cast<std::int64_t>(s.has_strain_reference));
  h5::write_attribute_u64(g, "rng_state", s.rng.data(), 4);
  h5::write_attribute(g, "steps_done", s.steps_done);
  h5::write_attribute(g, "polar_index", s.polar_index);
  h5::write_attribute(g, "last_polar_tau", s.last_polar_tau);
  h5::write_attribute(g, "max_inertial_number", s.max_inertial);
  h5::write_attribute(g, "dt", s.dt);
  h5::write_attribute(g, "particles", s.particles);
  h5::write_attribute(g, "contacts", s.contacts);
}

void read_state(hid_t g, RunState& s) {
  s.step = h5::read_int_attribute(g, "step");
  s.time = h5::read_double_attribute(g, "time");
  s.phase = h5::read_int_attribute(g, "phase");
  s.phase_step = h5::read_int_attribute(g, "phase_step");
  s.phase_name = h5::read_string_attribute(g, "phase_name");
  s.tau = h5::read_double_attribute(g, "tau");
  h5::read_attribute(g, "box", s.box.data(), 3);
  h5::read_attribute(g, "box_ref", s.box_ref.data(), 3);
  h5::read_attribute(g, "phase_box", s.phase_box.data(), 3);
  h5::read_attribute(g, "strain_reference", s.strain_reference.data(), 3);
  s.has_strain_reference = h5::read_int_attribute(g, "has_strain_reference") != 0;
  h5::read_attribute_u64(g, "rng_state", s.rng.data(), 4);
  s.steps_done = h5::read_int_attribute(g, "steps_done");
  s.polar_index = h5::read_int_attribute(g, "polar_index");
  s.last_polar_tau = h5::read_double_attribute(g, "last_polar_tau");
  s.max_inertial = h5::read_double_attribute(g, "max_inertial_number");
  s.dt = h5::read_double_attribute(g, "dt");
  s.particles = h5::read_int_attribute(g, "particles");
  s.contacts = h5::read_int_attribute(g, "contacts");
  if (s.particles <= 0 || s.contacts < 0) throw std::runtime_error("the particle or contact count is invalid");
}

}  // namespace

bool is_hdf5_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char sig[8] = {0};
  in.read(sig, 8);
  return in.gcount() == 8 && std::memcmp(sig, "\x89HDF\r\n\x1a\n", 8) == 0;
}

CheckpointIO write_checkpoint(const Comm& comm, const std::string& path, RunState state,
                              std::vector<ParticleRow> rows, std::vector<HistoryRecord> records) {
  const double t0 = now();
  const int P = comm.size(), me = comm.rank();
  const std::int64_t N = comm.sum(static_cast<std::int64_t>(rows.size()));
  std::int64_t max_id = -1;
  for (const auto& r : rows) max_id = std::max<std::int64_t>(max_id, r.id);
  if (comm.max(max_id) != N - 1) throw Error("internal: particle ids are not 0..N-1; cannot checkpoint");

  // Rows to the rank writing their block of ids.
  std::vector<ParticleRow> block;
  try {
    block = rows_to_id_blocks(comm, rows, N);
  } catch (const std::runtime_error& e) {
    throw Error(std::string("internal: checkpoint: ") + e.what());
  }
  std::vector<ParticleRow>().swap(rows);
  const std::int64_t begin = block_begin(N, P, me), count = static_cast<std::int64_t>(block.size());
  ParticleColumns c;
  c.resize(static_cast<size_t>(count));
  for (size_t k = 0; k < block.size(); ++k) {
    const ParticleRow& r = block[k];
    c.id[k] = r.id;
    c.key[k] = r.key;
    c.radius[k] = r.radius;
    c.mass[k] = r.mass;
    c.inertia[k] = r.inertia;
    for (int a = 0; a < 3; ++a) {
      c.pos[3 * k + a] = r.pos.c[a];
      c.pos_ref[3 * k + a] = r.pos_ref.c[a];
      c.v[3 * k + a] = r.v[a];
      c.w[3 * k + a] = r.w[a];
      c.f[3 * k + a] = r.f[a];
      c.t[3 * k + a] = r.t[a];
    }
  }
  std::vector<ParticleRow>().swap(block);
  // Contacts to the rank of the block of their lower id; sorted there, they are in global order.
  std::vector<HistoryRecord> rec = send_rows(comm, records, [&](const HistoryRecord& r) { return block_of(r.a, N, P); });
  std::vector<HistoryRecord>().swap(records);
  std::sort(rec.begin(), rec.end(), history_less);
  const std::int64_t M = comm.sum(static_cast<std::int64_t>(rec.size()));
  const std::int64_t roff = comm.exscan(static_cast<std::int64_t>(rec.size()));
  std::vector<std::uint32_t> pair(2 * rec.size());
  std::vector<double> spring(3 * rec.size());
  std::vector<std::uint8_t> cstate(rec.size());
  for (size_t k = 0; k < rec.size(); ++k) {
    pair[2 * k] = rec[k].a;
    pair[2 * k + 1] = rec[k].b;
    for (int a = 0; a < 3; ++a) spring[3 * k + a] = rec[k].xi[a];
    cstate[k] = rec[k].state;
  }
  const std::int64_t rec_count = static_cast<std::int64_t>(rec.size());
  std::vector<HistoryRecord>().swap(rec);

  state.particles = N;
  state.contacts = M;
  const std::string tmp = path + ".tmp";
  try {
    Handle file = h5::create_parallel(comm, tmp);
    h5::write_attribute(file.get(), "format", std::string(kCheckpointFormat));
    h5::write_attribute(file.get(), "format_version", kCheckpointVersion);
    h5::write_attribute(file.get(), "created_by", std::string("pardem-mpi ") + PARDEM_VERSION);
    h5::write_attribute(file.get(), "job_file", state.job_file);
    h5::write_attribute(file.get(), "job_text", state.job_text);
    h5::write_attribute(file.get(), "job_overrides", state.job_overrides);
    h5::write_attribute(file.get(), "ranks", static_cast<std::int64_t>(P));
    {
      Handle g = h5::create_group(file.get(), "state");
      write_state(g.get(), state);
    }
    Handle gp = h5::create_group(file.get(), "particles");
    const hid_t d = H5T_NATIVE_DOUBLE, u64 = H5T_NATIVE_UINT64;
    auto rows3 = [&](const char* name, hid_t type, size_t sz, const void* p, const char* what) {
      h5::write_rows(comm, gp.get(), name, type, sz, N, 3, begin, count, p, what);
    };
    auto rows1 = [&](const char* name, hid_t type, size_t sz, const void* p, const char* what) {
      h5::write_rows(comm, gp.get(), name, type, sz, N, 1, begin, count, p, what);
    };
    rows1("id", H5T_NATIVE_UINT32, 4, c.id.data(), "particle id (row = id)");
    rows3("position", u64, 8, c.pos.data(), "position as fixed-point fraction of the box: x = L * u / 2^64");
    rows3("position_ref", u64, 8, c.pos_ref.data(), "position at the last neighbor-list rebuild (fixed point)");
    rows1("key", u64, 8, c.key.data(), "summation-order key of the last rebuild");
    rows1("radius", d, 8, c.radius.data(), "radius");
    rows1("mass", d, 8, c.mass.data(), "mass");
    rows1("inertia", d, 8, c.inertia.data(), "moment of inertia");
    rows3("velocity", d, 8, c.v.data(), "velocity (peculiar, full step)");
    rows3("angular_velocity", d, 8, c.w.data(), "angular velocity (full step)");
    rows3("force", d, 8, c.f.data(), "force of the last evaluation (starts the next step)");
    rows3("torque", d, 8, c.t.data(), "torque of the last evaluation");
    Handle gc = h5::create_group(file.get(), "contacts");
    h5::write_rows(comm, gc.get(), "pair", H5T_NATIVE_UINT32, 4, M, 2, roff, rec_count,
                   pair.data(), "particle ids a < b of each touching contact");
    h5::write_rows(comm, gc.get(), "spring", d, 8, M, 3, roff, rec_count, spring.data(),
                   "tangential spring xi, oriented from a to b");
    h5::write_rows(comm, gc.get(), "state", H5T_NATIVE_UINT8, 1, M, 1, roff, rec_count,
                   cstate.data(), "contact state bits: 1 touching, 2 sliding");
  } catch (const std::runtime_error& e) {
    throw Error("checkpoint " + path + ": " + e.what());
  }
  comm.barrier();  // every rank has closed the file
  // Fault-injection hook for tests, PARDEM_TEST_CHECKPOINT_PAUSE=SECONDS[@N]: hold the complete
  // temporary file before the rename (at the N-th checkpoint of this process, or at every one),
  // so that a test can kill the run at the most delicate moment.
  static int written = 0;
  ++written;
  if (const char* pause = std::getenv("PARDEM_TEST_CHECKPOINT_PAUSE")) {
    const char* at = std::strchr(pause, '@');
    if (!at || std::atoi(at + 1) == written) {
      if (me == 0) {
        std::fprintf(stderr, "checkpoint %s written to %s, pausing %g s before the rename\n", path.c_str(),
                     tmp.c_str(), std::atof(pause));
        std::fflush(stderr);
      }
      struct timespec ts{static_cast<time_t>(std::atof(pause)), 0};
      nanosleep(&ts, nullptr);
    }
  }
  if (me == 0 && std::rename(tmp.c_str(), path.c_str()) != 0)
    throw Error("checkpoint: cannot rename " + tmp + " to " + path);
  comm.barrier();
  CheckpointIO io;
  io.seconds = now() - t0;
  io.bytes = N * static_cast<std::int64_t>(4 + 7 * 8 + 3 * 8 * 4 + 8 * 3) + M * (8 + 24 + 1);
  return io;
}

CheckpointIO read_checkpoint(const Comm& comm, const std::string& path, RunState& state,
                             std::vector<ParticleRow>& rows, std::vector<HistoryRecord>& records) {
  const double t0 = now();
  auto fail = [&](const std::string& why) -> Error { return Error(path + ": " + why, kExitCheckpoint); };
  struct stat st;
  if (stat(path.c_str(), &st) != 0) throw fail("cannot open checkpoint: no such file");
  if (!is_hdf5_file(path)) throw fail("not a pardem-mpi checkpoint: not an HDF5 file");
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // our messages, not HDF5's error stack
  Handle file = h5::open_parallel(comm, path);
  if (!file.valid()) throw fail("cannot open the HDF5 file: it is truncated or damaged");
  const int P = comm.size(), me = comm.rank();
  try {
    if (!h5::has_attribute(file.get(), "format"))
      throw std::runtime_error("not a pardem-mpi checkpoint (an HDF5 file without the 'format' attribute)");
    const std::string format = h5::read_string_attribute(file.get(), "format");
    if (format != kCheckpointFormat)
      throw std::runtime_error("not a pardem-mpi checkpoint (format '" + format + "')");
    const std::int64_t version = h5::read_int_attribute(file.get(), "format_version");
    if (version != kCheckpointVersion)
      throw std::runtime_error("checkpoint format version " + std::to_string(version) + ", this pardem-mpi reads version " +
                               std::to_string(kCheckpointVersion));
    state.job_text = h5::read_string_attribute(file.get(), "job_text");
    state.job_overrides = h5::read_string_attribute(file.get(), "job_overrides");
    state.job_file = h5::read_string_attribute(file.get(), "job_file");
    if (H5Lexists(file.get(), "state", H5P_DEFAULT) <= 0) throw std::runtime_error("group 'state' is missing");
    {
      Handle g(H5Gopen2(file.get(), "state", H5P_DEFAULT), H5Gclose);
      read_state(g.get(), state);
    }
    const std::int64_t N = state.particles, M = state.contacts;
    for (const char* g : {"particles", "contacts"})
      if (H5Lexists(file.get(), g, H5P_DEFAULT) <= 0) throw std::runtime_error(std::string("group '") + g + "' is missing");
    Handle gp(H5Gopen2(file.get(), "particles", H5P_DEFAULT), H5Gclose);
    const std::int64_t begin = block_begin(N, P, me), count = block_begin(N, P, me + 1) - begin;
    ParticleColumns c;
    c.resize(static_cast<size_t>(count));
    const hid_t d = H5T_NATIVE_DOUBLE, u64 = H5T_NATIVE_UINT64;
    auto rows3 = [&](const char* name, hid_t type, size_t sz, void* p) {
      h5::read_rows(comm, gp.get(), name, type, sz, N, 3, begin, count, p);
    };
    auto rows1 = [&](const char* name, hid_t type, size_t sz, void* p) {
      h5::read_rows(comm, gp.get(), name, type, sz, N, 1, begin, count, p);
    };
    rows1("id", H5T_NATIVE_UINT32, 4, c.id.data());
    rows3("position", u64, 8, c.pos.data());
    rows3("position_ref", u64, 8, c.pos_ref.data());
    rows1("key", u64, 8, c.key.data());
    rows1("radius", d, 8, c.radius.data());
    rows1("mass", d, 8, c.mass.data());
    rows1("inertia", d, 8, c.inertia.data());
    rows3("velocity", d, 8, c.v.data());
    rows3("angular_velocity", d, 8, c.w.data());
    rows3("force", d, 8, c.f.data());
    rows3("torque", d, 8, c.t.data());
    bool ids_ok = true;
    rows.resize(static_cast<size_t>(count));
    for (std::int64_t q = 0; q < count; ++q) {
      const size_t k = static_cast<size_t>(q);
      ParticleRow& r = rows[k];
      r.id = c.id[k];
      ids_ok &= r.id == static_cast<std::uint64_t>(begin + q) && c.radius[k] > 0 && c.mass[k] > 0;
      r.key = c.key[k];
      r.radius = c.radius[k];
      r.mass = c.mass[k];
      r.inertia = c.inertia[k];
      for (int a = 0; a < 3; ++a) {
        r.pos.c[a] = c.pos[3 * k + a];
        r.pos_ref.c[a] = c.pos_ref[3 * k + a];
        r.v[a] = c.v[3 * k + a];
        r.w[a] = c.w[3 * k + a];
        r.f[a] = c.f[3 * k + a];
        r.t[a] = c.t[3 * k + a];
      }
    }
    if (comm.any(!ids_ok)) throw std::runtime_error("particle rows are not the ids 0..N-1 with positive radius and mass");
    Handle gc(H5Gopen2(file.get(), "contacts", H5P_DEFAULT), H5Gclose);
    const std::int64_t rbegin = block_begin(M, P, me), rcount = block_begin(M, P, me + 1) - rbegin;
    std::vector<std::uint32_t> pair(2 * static_cast<size_t>(rcount));
    std::vector<double> spring(3 * static_cast<size_t>(rcount));
    std::vector<std::uint8_t> cstate(static_cast<size_t>(rcount));
    h5::read_rows(comm, gc.get(), "pair", H5T_NATIVE_UINT32, 4, M, 2, rbegin, rcount, pair.data());
    h5::read_rows(comm, gc.get(), "spring", d, 8, M, 3, rbegin, rcount, spring.data());
    h5::read_rows(comm, gc.get(), "state", H5T_NATIVE_UINT8, 1, M, 1, rbegin, rcount, cstate.data());
    records.resize(static_cast<size_t>(rcount));
    bool pairs_ok = true;
    for (size_t k = 0; k < records.size(); ++k) {
      HistoryRecord& r = records[k];
      r.a = pair[2 * k];
      r.b = pair[2 * k + 1];
      r.xi = Vec3(spring[3 * k], spring[3 * k + 1], spring[3 * k + 2]);
      r.state = cstate[k];
      pairs_ok &= r.a < r.b && static_cast<std::int64_t>(r.b) < N;
    }
    if (comm.any(!pairs_ok)) throw std::runtime_error("contact rows are not valid id pairs a < b < N");
  } catch (const std::runtime_error& e) {
    throw fail(e.what());
  }
  CheckpointIO io;
  io.seconds = now() - t0;
  io.bytes = state.particles * static_cast<std::int64_t>(4 + 7 * 8 + 3 * 8 * 4 + 8 * 3) + state.contacts * (8 + 24 + 1);
  return io;
}

}  // namespace pardem::io
