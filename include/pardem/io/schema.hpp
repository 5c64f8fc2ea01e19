#pragma once
// The types of the job-file schema that the phase kinds' files also use (their key rows): a key's
// type, its range, whether it is required, and the value read. load_job() (src/io/job.cpp) reads
// every key through these; src/io/job_schema.hpp adds the TOML side.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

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
  Kind,        // one of the registered phase kinds' names
  NotAllZero,  // array with at least one non-zero element
  GridRule,    // array either all 0 or all >= 1
  Choice,      // string: one of the row's `choices` (space-separated)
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
constexpr Range kPositive = R('(', 0, kInf, ')');
constexpr Range kNonNegative = R('[', 0, kInf, ')');

struct Value {
  double x = 0;        // Float, and Int as a double
  std::int64_t i = 0;  // Int
  bool b = false;
  std::string s;
  std::vector<double> list;
};

enum class Need { Optional, Required };

}  // namespace pardem::io::schema
