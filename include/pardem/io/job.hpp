#pragma once
// The job description, as read from a TOML job file (plus --set overrides) and validated.
// Every key is documented in docs/job-file.md; load_job() rejects unknown keys, wrong types and
// out-of-range values with messages that name the file, the line and the key.
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "pardem/contact/linear_spring_dashpot.hpp"
#include "pardem/io/phase_kind.hpp"
#include "pardem/io/schema.hpp"

namespace pardem::io {

// One [[phase]] table: the keys every phase has, and those of its kind (by name, typed by the
// kind's rows; defaults filled in). A kind's file reads its values with the accessors below.
struct PhaseSpec {
  std::string name;       // unique; used in output and messages
  std::string kind;       // a registered kind's name (run/phase_kind.hpp)
  long output_every = 0;  // steps between time-series rows (0 = output.every)
  int line = 0;           // line of the [[phase]] header in the job file
  std::map<std::string, schema::Value> values;

  bool has(const std::string& key) const { return values.count(key) != 0; }  // given or defaulted
  // The value of `key` (0, false, "" or empty when the kind's row has no default and it is absent).
  double number(const std::string& key) const;
  std::int64_t integer(const std::string& key) const;
  bool flag(const std::string& key) const;
  std::string text(const std::string& key) const;
  std::array<double, 3> triple(const std::string& key) const;
  std::vector<double> list(const std::string& key) const;
  void set_number(const std::string& key, double x) { values[key].x = x; }  // (derived values)
};

struct Job {
  std::string file;                    // path as given
  std::string text;                    // the job file's full text (stored in checkpoints)
  std::vector<std::string> overrides;  // --set arguments as given

  std::string name;        // [job] name
  std::string output_dir;  // [job] output, default "run/<name>"

  struct Particles {
    long count = 0;               // N (with a gas phase; not with start_from)
    double radius_mean = 1.0;     // mean of the uniform radius distribution
    double polydispersity = 1.0;  // w = r_max / r_min >= 1
    double density = 0.0;
    std::uint64_t seed = 1;
    // How the gas phase creates them: "random" (random sequential addition of the whole gas on
    // every rank, the paper's jobs) or "lattice" (each rank only its share, run/lattice_gas.cpp)
    enum class Generator { Random, Lattice } generator = Generator::Random;
    std::string start_from;  // starting state: a pardem-mpi checkpoint (.h5), a CSV particle
                             // file or a LAMMPS data file (resolved next to the job file)
  } particles;

  struct Box {
    std::array<double, 3> aspect{1.0, 1.0, 1.0};  // Lx:Ly:Lz of a generated box
  } box;

  struct Contact {
    contact::LawParams law;       // the model, its parameters and mu: the law's own struct, used as read
    double impact_speed = 0.0;    // Hertz-Mindlin: the largest expected impact speed (sets tc and dt)
    bool general_kernel = false;  // kernel = "general": every term; "auto": the variant the scene needs
  } contact;

  struct Damping {
    double translational = 0.0;  // gamma_bt: f = -gamma_bt v
    double rotational = 0.0;     // gamma_br: torque = -gamma_br omega
  } damping;

  struct Time {
    double dt = 0.0;                       // absolute time step, or
    double dt_over_tc = 0.0;               // dt as a fraction of the smallest pair's contact duration
                                           // (exactly one of dt and dt_over_tc is non-zero)
    enum class Scheme { Predictor, HalfStep };
    Scheme integrator = Scheme::Predictor;  // "predictor" or "half-step" (dissipation from mid-step velocities)
  } time;

  struct Neighbors {
    double skin = 0.0;  // Verlet skin (length)
  } neighbors;

  struct Decomposition {
    enum class Kind { Grid, Metis };
    Kind kind = Kind::Grid;            // "grid" or "metis" (a graph partition of the cell grid)
    std::array<int, 3> grid{0, 0, 0};  // grid: ranks per axis; all 0 = automatic
    bool rebalance = true;             // metis: repartition when the work is uneven
    double rebalance_threshold = 1.1;  // metis: ... when max/mean pair-list work exceeds this
  } decomposition;

  struct Output {
    long every = 1000;               // steps between time-series rows
    std::vector<double> polar_tau;   // tau values (deform phases) at which to write polar data
    double progress_seconds = 10.0;  // wall seconds between progress lines (0 = off)
    bool timeseries = true;
    bool particle_files = false;  // particles-<phase>.csv at the end of every phase
    long snapshot_every = 0;      // steps between particle snapshots (HDF5 + XDMF; 0 = off)
  } output;

  struct Checkpoint {
    bool at_phase_end = true;  // checkpoint-<phase>.h5 when each phase ends
    long every_steps = 0;      // checkpoint-step<N>.h5 every so many steps (0 = off)
    double every_minutes = 0;  // ... and every so many minutes of wall time (0 = off)
    long keep = 2;             // periodic checkpoints kept (the newest)
    bool on_signal = true;     // SIGTERM / SIGUSR1: finish the step, checkpoint, exit 75
    // After the step that brings the step count to one of these: checkpoint, exit 75, as on a
    // signal (cuts at known steps: tests, and chains whose links must end at given steps).
    std::vector<std::int64_t> stop_at_steps;
  } checkpoint;

  struct Safety {
    double max_overlap = 0.6;        // stop if delta / min(a_i, a_j) exceeds this (the paper's
                                     // compression to v = 0.82 reaches about 0.5)
    bool allow_unstable_dt = false;  // run with dt above the stability bound (experts, tests):
                                     // a blow-up is then caught by the checks while it grows
  } safety;

  std::vector<PhaseSpec> phases;

  // "file:line" of each key that was given (key path: "contact.mu", "phase.load.period"),
  // "--set" for overrides; used by later checks to name the key.
  std::map<std::string, std::string> where;
  std::string locate(const std::string& key) const;  // "jobs/x.toml:12: contact.mu"
};

// Reads, overrides and validates a job file. `overrides` are "key.path=value" strings whose value
// is TOML syntax (numbers, strings, arrays, true/false; a bare word is taken as a string); `kinds`
// the phase kinds a [[phase]] may have (run/phase_kind.hpp: pardem::phase_kind_table()).
// Throws JobError with every problem found, one per line.
Job load_job(const std::string& path, const std::vector<std::string>& overrides, const PhaseKindTable& kinds);

}  // namespace pardem::io
