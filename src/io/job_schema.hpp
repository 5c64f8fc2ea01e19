#pragma once
// The job-file schema: one row per key (type, range, default, phase kinds, where it is stored).
// load_job() (job.cpp) is generic over these rows; docs/job-file.md documents the same rows.
#include <toml++/toml.h>

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "pardem/io/job.hpp"

namespace pardem::io::schema {

enum class Type {
  Int,    // TOML integer
  Float,  // TOML float or integer
  Bool,
  String,
  Int3,       // array of exactly 3 integers
  Float3,     // array of exactly 3 numbers
  FloatList,  // array of numbers, any length
  IntList,    // array of integers, any length
};

// Checks beyond type and range.
enum class Extra {
  None,
  Identifier,  // string matching [A-Za-z0-9._-]+
  Kind,        // one of the phase kind names; the converted Value carries the kind in `i`
  NotAllZero,  // array with at least one non-zero element
  GridRule,    // array either all 0 or all >= 1
  Integrator,  // "predictor" or "half-step"
  Kernel,      // "auto" or "general"
  Partition,   // decomposition.kind: "grid" or "metis"
  Solver,      // "lmvm", "bncg" or "fire"
};

constexpr double kInf = std::numeric_limits<double>::infinity();

// An interval; applies to the value, or to every element of an array.
struct Range {
  bool lo_open = false;
  double lo = -kInf;
  double hi = kInf;
  bool hi_open = false;
};

// Interval notation: R('(', 0, 1, ']') is (0, 1]. An infinite end is always open, so inf and nan
// never pass a range check.
constexpr Range R(char lb, double lo, double hi, char rb) {
  return {lb == '(' || lo == -kInf, lo, hi, rb == ')' || hi == kInf};
}
constexpr Range kAny = R('(', -kInf, kInf, ')');

struct Value {
  double x = 0;        // Float, and Int as a double
  std::int64_t i = 0;  // Int, and the phase kind for Extra::Kind
  bool b = false;
  std::string s;
  std::vector<double> list;
};

enum class Need { Optional, Required };

template <class Target>
struct KeySpec {
  const char* table;  // "contact", ... for Job keys; "phase" for phase keys
  const char* key;
  Type type;
  Range range;
  Need need;
  const char* def;  // default as TOML text; nullptr: required, or derived in job.cpp
  void (*set)(Target&, const Value&);
  unsigned kinds = 0;  // phase keys: mask of kind_bit(); 0 for Job keys
  Extra extra = Extra::None;
};

constexpr unsigned kind_bit(PhaseKind k) { return 1u << static_cast<unsigned>(k); }
constexpr unsigned kAllKinds = 0x1fu;

const std::vector<KeySpec<Job>>& job_keys();          // in section order
const std::vector<KeySpec<PhaseSpec>>& phase_keys();  // common keys first, then by kind
const std::vector<std::string>& section_names();      // job, particles, ..., safety (not phase)

bool is_identifier(const std::string& s);  // [A-Za-z0-9._-]+
std::optional<PhaseKind> kind_from_name(const std::string& s);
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
bool convert(Type type, const Range& range, Extra extra, const toml::node& node, Value& out, Problem& problem);

// Parses TOML value text ("1.5", "[1, 2]", "'s'") as the document "v = <text>"; the value is the
// table's "v". nullopt if that is not valid TOML.
std::optional<toml::table> parse_value(const std::string& text);

}  // namespace pardem::io::schema
