#pragma once
// What the job reader needs of a phase kind: its name, its keys (rows of the schema) and the rules
// between them. The kinds themselves (with their plan, box driver and stop test) are registered in
// the run module (include/pardem/run/phase_kind.hpp); load_job() is given their table.
#include <string>
#include <vector>

#include "pardem/io/schema.hpp"

namespace pardem::io {

struct PhaseSpec;

// One key of a phase kind.
struct PhaseKey {
  const char* key;
  schema::Type type;
  schema::Range range;
  schema::Need need;
  const char* def = nullptr;  // default as TOML text; nullptr: required, or absent (0 / "" when read)
  schema::Extra extra = schema::Extra::None;
  const char* choices = nullptr;  // Extra::Choice: the allowed strings, space-separated
};

// The rules between a phase's keys, reported with the file, line and key (src/io/job.cpp).
class PhaseChecks {
 public:
  virtual ~PhaseChecks() = default;
  virtual bool given(const std::string& key) const = 0;  // the key is in this phase's table
  virtual bool valid(const std::string& key) const = 0;  // and its value passed its row (or absent)
  // Reports a problem of `key` (named "phase.<name>.<key>" at its line, or the phase's header line).
  virtual void report(const std::string& key, const std::string& why) = 0;
  // A problem of the phase as a whole, located at `key` (or the header line when it is absent).
  virtual void report_phase(const std::string& key, const std::string& why) = 0;
  void exactly_one(const std::string& a, const std::string& b);
  void at_most_one(const std::string& a, const std::string& b);
};

struct PhaseKindInfo {
  std::string name;
  std::vector<PhaseKey> keys;  // besides name, kind and output_every (every kind's)
  // Rules between the keys; may set derived values in the spec (e.g. a duration).
  void (*check)(PhaseChecks&, PhaseSpec&) = nullptr;
  bool creates_particles = false;  // the first phase only; particles.count instead of start_from
  bool frictionless = false;       // refused with contact.mu > 0 (an energy minimisation)
};

using PhaseKindTable = std::vector<const PhaseKindInfo*>;

}  // namespace pardem::io
