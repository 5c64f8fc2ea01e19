#pragma once
// The job-file schema: one row per key (type, range, default, where it is stored); the phase kinds'
// keys are rows of their kinds (io/phase_kind.hpp).
// load_job() (job.cpp) is generic over these rows; docs/job-file.md documents the same rows.
#include <toml++/toml.h>

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "pardem/io/job.hpp"
#include "pardem/io/schema.hpp"

namespace pardem::io::schema {

template <class Target>
struct KeySpec {
  const char* table;  // "contact", ... for Job keys; "phase" for phase keys
  const char* key;
  Type type;
  Range range;
  Need need;
  const char* def;  // default as TOML text; nullptr: required, or derived in job.cpp
  void (*set)(Target&, const Value&);
  Extra extra = Extra::None;
  const char* choices = nullptr;  // Extra::Choice: the allowed strings, space-separated
};

const std::vector<KeySpec<Job>>& job_keys();          // in section order
const std::vector<KeySpec<PhaseSpec>>& common_phase_keys();  // name, kind, output_every
const std::vector<std::string>& section_names();      // job, particles, ..., safety (not phase)

bool is_identifier(const std::string& s);  // [A-Za-z0-9._-]+
const char* type_name(const toml::node& n);                  // "integer", "float", "string", ...
std::string number_text(double x, Type type = Type::Float);  // as in messages: "0.1", "2e-06"

// Why a value was rejected.
struct Problem {
  const toml::node* bad = nullptr;  // the value, or the offending array element
  std::string suffix;               // "[1]" for an element, else empty
  std::string what;                 // "must be >= 0, got -0.1"
};

// Converts `node` to `out` if it has the type, the range and the extra property; else returns
// false and says why in `problem`.
bool convert(Type type, const Range& range, Extra extra, const char* choices, const toml::node& node, Value& out,
             Problem& problem);

// Parses TOML value text ("1.5", "[1, 2]", "'s'") as the document "v = <text>"; the value is the
// table's "v". nullopt if that is not valid TOML.
std::optional<toml::table> parse_value(const std::string& text);

}  // namespace pardem::io::schema
