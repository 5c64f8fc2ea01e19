// Checkpoint files: see include/pardem/io/checkpoint.hpp and docs/checkpoints.md for the schema.
#include "pardem/io/checkpoint.hpp"

#include <unistd.h>

#include <cerrno>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <type_traits>

#include "checkpoint_contacts.hpp"
#include "checkpoint_guard.hpp"
#include "hdf5_util.hpp"
#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/io/input_file.hpp"
#include "pardem/parallel/redistribute.hpp"

namespace pardem::io {

namespace {

using h5::Handle;

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// How a row field is stored: HDF5 element type and size, elements per particle.
template <class T>
struct ColumnType;
template <>
struct ColumnType<std::uint32_t> {
  static hid_t h5() { return H5T_NATIVE_UINT32; }
  static constexpr size_t size = 4, width = 1;
};
template <>
struct ColumnType<std::uint64_t> {
  static hid_t h5() { return H5T_NATIVE_UINT64; }
  static constexpr size_t size = 8, width = 1;
};
template <>
struct ColumnType<double> {
  static hid_t h5() { return H5T_NATIVE_DOUBLE; }
  static constexpr size_t size = 8, width = 1;
};
template <>
struct ColumnType<FixedPos> {
  static hid_t h5() { return H5T_NATIVE_UINT64; }
  static constexpr size_t size = 8, width = 3;
};
template <>
struct ColumnType<Vec3> {
  static hid_t h5() { return H5T_NATIVE_DOUBLE; }
  static constexpr size_t size = 8, width = 3;
};

// Bytes of one particle's row in the file (the sum over the field list).
std::int64_t row_bytes() {
  std::int64_t n = 0;
  for_each_row_field([&](const char*, const char*, auto member, auto) {
    using T = std::remove_reference_t<decltype(ParticleRow{}.*member)>;
    n += static_cast<std::int64_t>(ColumnType<T>::size * ColumnType<T>::width);
  });
  return n;
}
constexpr std::int64_t kContactBytes = 2 * 4 + 3 * 8 + 1;  // pair, spring, state

// Ids per writer and round. A round holds on a rank its rows of the window (grouped by writer: in
// id order, they already are), the block it writes and one column of it: ~2 x 184 bytes x 2^16
// on 2 ranks, ~25 MB (at N = 1e7, 76 rounds).
constexpr std::int64_t kWriterIds = 1 << 16;

// Ids per round (PARDEM_TEST_CHECKPOINT_WINDOW=K: K, so that small tests take many rounds).
std::int64_t round_window(std::int64_t N, int P) {
  const char* test = std::getenv("PARDEM_TEST_CHECKPOINT_WINDOW");
  const std::int64_t w = test && std::atoll(test) > 0 ? std::atoll(test) : P * kWriterIds;
  return std::max<std::int64_t>(1, std::min(N, w));
}

// The particle columns in /particles, round by round: each round's window of ids goes to its P
// writers (contiguous blocks of the window), which place the rows by id and write their block
// of every column.
void write_particles(const Comm& comm, hid_t group, RowSource& source, std::int64_t N, std::int64_t W) {
  const int P = comm.size(), me = comm.rank();
  std::vector<h5::RowsDataset> columns;
  columns.reserve(16);
  for_each_row_field([&](const char* name, const char* what, auto member, auto) {
    using T = std::remove_reference_t<decltype(ParticleRow{}.*member)>;
    using C = ColumnType<T>;
    static_assert(sizeof(T) == C::size * C::width, "a row field is not a packed array of its elements");
    columns.emplace_back(group, name, C::h5(), C::size, N, static_cast<int>(C::width), what);
  });
  for (std::int64_t lo = 0; lo < N; lo += W) {
    const std::int64_t n = std::min(N, lo + W) - lo, begin = lo + block_begin(n, P, me);
    std::vector<ParticleRow> block;
    {
      std::vector<ParticleRow> mine;
      source.rows(lo, lo + n, mine);
      block = send_rows(comm, std::move(mine), [&](const ParticleRow& r) {
        // (a row outside the window, from a faulty source, fails place_by_id, on its writer)
        return block_of(std::clamp<std::int64_t>(static_cast<std::int64_t>(r.id) - lo, 0, n - 1), n, P);
      });
    }
    const bool placed =
        static_cast<std::int64_t>(block.size()) == lo + block_begin(n, P, me + 1) - begin && place_by_id(block, begin);
    if (comm.any(!placed)) throw std::runtime_error("internal: the particle ids are not 0..N-1");
    size_t c = 0;
    std::vector<char> column;
    std::vector<std::string> why(columns.size());
    for_each_row_field([&](const char*, const char*, auto member, auto) {
      using T = std::remove_reference_t<decltype(ParticleRow{}.*member)>;
      column.resize(block.size() * sizeof(T));
      for (size_t k = 0; k < block.size(); ++k)
        std::memcpy(column.data() + k * sizeof(T), &(block[k].*member), sizeof(T));
      why[c] = columns[c].write_own(begin, static_cast<std::int64_t>(block.size()), column.data());
      ++c;
    });
    h5::agree_written(comm, columns, why);  // (once a round: a full disk may fail one rank only)
  }
  for (h5::RowsDataset& d : columns) d.finish(comm);
}

template <class T>
void read_column(const Comm& comm, hid_t group, const char* name, std::int64_t N, std::int64_t begin,
                 std::vector<ParticleRow>& rows, T ParticleRow::*member) {
  using C = ColumnType<T>;
  std::vector<char> column(rows.size() * sizeof(T));
  h5::read_rows(comm, group, name, C::h5(), C::size, N, static_cast<int>(C::width), begin,
                static_cast<std::int64_t>(rows.size()), column.data());
  for (size_t k = 0; k < rows.size(); ++k)
    std::memcpy(static_cast<void*>(&(rows[k].*member)), column.data() + k * sizeof(T), sizeof(T));
}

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
  if (!s.driver_state.empty()) {  // (only in the middle of a phase whose box driver has a state)
    h5::write_attribute(g, "driver_state_size", static_cast<std::int64_t>(s.driver_state.size()));
    h5::write_attribute(g, "driver_state", s.driver_state.data(), static_cast<int>(s.driver_state.size()));
  }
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
  s.driver_state.clear();
  if (h5::has_attribute(g, "driver_state_size")) {
    const std::int64_t n = h5::read_int_attribute(g, "driver_state_size");
    if (n <= 0 || n > 1024) throw std::runtime_error("the box driver's state size is invalid");
    s.driver_state.resize(static_cast<size_t>(n));
    h5::read_attribute(g, "driver_state", s.driver_state.data(), static_cast<int>(n));
  }
}

// Fault-injection hook for tests, PARDEM_TEST_CHECKPOINT_PAUSE=SECONDS[@N]: hold the complete
// temporary file before the rename (at the N-th checkpoint of this process, or at every one),
// so that a test can kill the run at the most delicate moment.
void pause_before_rename(const std::string& path, const std::string& tmp, int me) {
  static int written = 0;
  ++written;
  if (const char* pause = std::getenv("PARDEM_TEST_CHECKPOINT_PAUSE")) {
    const char* at = std::strchr(pause, '@');
    if (!at || std::atoi(at + 1) == written) {
      if (me == 0) {
        std::fprintf(stderr, "checkpoint %s written to %s, pausing %g s before the rename\n", path.c_str(), tmp.c_str(),
                     std::atof(pause));
        std::fflush(stderr);
      }
      struct timespec ts {
        static_cast<time_t>(std::atof(pause)), 0
      };
      nanosleep(&ts, nullptr);
    }
  }
}

// Before anything is allocated for them: the datasets are stored whole (contiguous, not
// compressed), so the file holds at least their bytes. Ids are 32-bit.
void check_counts(std::int64_t N, std::int64_t M, std::int64_t file_size) {
  const double data = static_cast<double>(N) * row_bytes() + static_cast<double>(M) * kContactBytes;
  if (N > 4294967295LL || M > 4294967295LL * 64 || data > static_cast<double>(file_size))
    throw std::runtime_error(
        format("the header says %lld particles and %lld contacts (%.0f bytes of data), the file "
               "has %lld bytes: it is truncated or damaged",
               static_cast<long long>(N), static_cast<long long>(M), data, static_cast<long long>(file_size)));
}

}  // namespace

bool is_hdf5_file(const std::string& path) {
  std::string why;
  const int fd = open_input(path, why);  // (a FIFO or a device is none, and is not waited for)
  if (fd < 0) return false;
  char sig[8] = {0};
  const bool read = ::read(fd, sig, 8) == 8;
  close(fd);
  return read && std::memcmp(sig, "\x89HDF\r\n\x1a\n", 8) == 0;
}

CheckpointIO write_checkpoint(const Comm& comm, const std::string& path, RunState state, RowSource& source) {
  const double t0 = now();
  const int P = comm.size(), me = comm.rank();
  const std::int64_t N = comm.sum(source.particles());
  if (comm.max(source.max_id()) != N - 1) throw Error("internal: particle ids are not 0..N-1; cannot checkpoint");
  const std::int64_t M = comm.sum(source.contacts());
  // Rolling and torsion springs (contact/rolling_torsion.hpp): written when any is non-zero, read
  // as zeros when absent, so jobs without them keep their files.
  const bool roll = comm.any(source.rolling());
  const std::int64_t W = round_window(N, P);
  source.set_window(W);
  state.particles = N;
  state.contacts = M;
  const std::string tmp = path + ".tmp";
  check_space(comm, path, static_cast<double>(N * row_bytes() + M * kContactBytes) * 1.05 + 65536);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // our messages, not HDF5's error stack
  errno = 0;
  Handle file;
  try {
    file = h5::create_parallel(comm, tmp);
    h5::write_attribute(file.get(), "format", std::string(kCheckpointFormat));
    h5::write_attribute(file.get(), "format_version", kCheckpointVersion);
    h5::write_attribute(file.get(), "created_by", std::string("pardem-mpi ") + PARDEM_VERSION);
    h5::write_attribute(file.get(), "job_file", state.job_file);
    h5::write_attribute(file.get(), "job_text", state.job_text);
    h5::write_attribute(file.get(), "job_overrides", state.job_overrides);
    h5::write_attribute(file.get(), "run_id", state.run_id);
    h5::write_attribute(file.get(), "ranks", static_cast<std::int64_t>(P));
    {
      Handle g = h5::create_group(file.get(), "state");
      write_state(g.get(), state);
    }
    {
      Handle gp = h5::create_group(file.get(), "particles");
      write_particles(comm, gp.get(), source, N, W);
    }
    Handle gc = h5::create_group(file.get(), "contacts");
    write_contacts(comm, gc.get(), source, {N, W, M, roll});
    gc.reset();
    // The metadata is written at the flush: it fails, too, on a full disk.
    const bool flushed = H5Fflush(file.get(), H5F_SCOPE_LOCAL) >= 0;
    const std::string why = flushed ? "" : h5::error_text();
    if (comm.any(!flushed)) throw std::runtime_error("cannot flush the file" + (why.empty() ? "" : ": " + why));
    file.reset();
  } catch (const std::runtime_error& e) {
    // A file whose close fails is left half-closed inside HDF5, which crashes when it closes it
    // again at MPI_Finalize: free the space first (truncate the temporary file), then close.
    const int err = errno;
    if (me == 0 && file.valid()) (void)!truncate(tmp.c_str(), 0);
    comm.barrier();
    file.reset();
    write_failed(comm, path, tmp, e.what(), err);
  }
  comm.barrier();  // every rank has closed the file
  pause_before_rename(path, tmp, me);
  if (me == 0 && std::rename(tmp.c_str(), path.c_str()) != 0)
    throw Error("checkpoint: cannot rename " + tmp + " to " + path);
  comm.barrier();
  CheckpointIO io;
  io.seconds = now() - t0;
  io.bytes = N * row_bytes() + M * kContactBytes;
  return io;
}

CheckpointIO read_checkpoint(const Comm& comm, const std::string& path, RunState& state, std::vector<ParticleRow>& rows,
                             std::vector<HistoryRecord>& records) {
  const double t0 = now();
  auto fail = [&](const std::string& why) -> Error { return Error(path + ": " + why, kExitCheckpoint); };
  std::int64_t size = 0;
  const std::string why = input_file_problem(path, &size);
  if (!why.empty()) throw fail("cannot open checkpoint: " + why);
  if (!is_hdf5_file(path)) throw fail("not a pardem-mpi checkpoint: not an HDF5 file");
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // our messages, not HDF5's error stack
  Handle file = h5::open_parallel(comm, path);
  if (!file.valid()) throw fail("cannot open the HDF5 file: it is truncated or damaged");
  const int P = comm.size(), me = comm.rank();
  try {
    if (!h5::has_attribute(file.get(), "format"))
      throw std::runtime_error("not a pardem-mpi checkpoint (an HDF5 file without the 'format' attribute)");
    const std::string format = h5::read_string_attribute(file.get(), "format");
    if (format != kCheckpointFormat) throw std::runtime_error("not a pardem-mpi checkpoint (format '" + format + "')");
    const std::int64_t version = h5::read_int_attribute(file.get(), "format_version");
    if (version != kCheckpointVersion)
      throw std::runtime_error("checkpoint format version " + std::to_string(version) +
                               ", this pardem-mpi reads version " + std::to_string(kCheckpointVersion));
    state.job_text = h5::read_string_attribute(file.get(), "job_text");
    state.job_overrides = h5::read_string_attribute(file.get(), "job_overrides");
    state.job_file = h5::read_string_attribute(file.get(), "job_file");
    state.run_id = h5::has_attribute(file.get(), "run_id") ? h5::read_string_attribute(file.get(), "run_id") : "";
    if (H5Lexists(file.get(), "state", H5P_DEFAULT) <= 0) throw std::runtime_error("group 'state' is missing");
    {
      Handle g(H5Gopen2(file.get(), "state", H5P_DEFAULT), H5Gclose);
      read_state(g.get(), state);
    }
    const std::int64_t N = state.particles, M = state.contacts;
    check_counts(N, M, size);
    for (const char* g : {"particles", "contacts"})
      if (H5Lexists(file.get(), g, H5P_DEFAULT) <= 0)
        throw std::runtime_error(std::string("group '") + g + "' is missing");
    Handle gp(H5Gopen2(file.get(), "particles", H5P_DEFAULT), H5Gclose);
    const std::int64_t begin = block_begin(N, P, me), count = block_begin(N, P, me + 1) - begin;
    rows.assign(static_cast<size_t>(count), ParticleRow{});
    for_each_row_field([&](const char* name, const char*, auto member, auto) {
      read_column(comm, gp.get(), name, N, begin, rows, member);
    });
    bool ids_ok = true;
    for (std::int64_t q = 0; q < count; ++q) {
      const ParticleRow& r = rows[static_cast<size_t>(q)];
      ids_ok &= r.id == static_cast<std::uint64_t>(begin + q) && r.radius > 0 && r.mass > 0;
    }
    if (comm.any(!ids_ok))
      throw std::runtime_error("particle rows are not the ids 0..N-1 with positive radius and mass");
    Handle gc(H5Gopen2(file.get(), "contacts", H5P_DEFAULT), H5Gclose);
    const bool pairs_ok = read_contact_records(comm, gc.get(), M, N, records);
    if (comm.any(!pairs_ok)) throw std::runtime_error("contact rows are not valid id pairs a < b < N");
  } catch (const std::runtime_error& e) {
    throw fail(e.what());
  }
  CheckpointIO io;
  io.seconds = now() - t0;
  io.bytes = state.particles * row_bytes() + state.contacts * kContactBytes;
  return io;
}

}  // namespace pardem::io
