#include "job_schema.hpp"

#include <algorithm>
#include <cctype>
#include <climits>
#include <cstdio>

namespace pardem::io::schema {
namespace {

template <class T, std::size_t N>
void copy_list(std::array<T, N>& to, const Value& v) {
  std::copy(v.list.begin(), v.list.end(), to.begin());
}

bool in_range(const Range& r, double x) {
  return (r.lo_open ? x > r.lo : x >= r.lo) && (r.hi_open ? x < r.hi : x <= r.hi);
}

std::string range_text(const Range& r, Type type) {
  const std::string lo = number_text(r.lo, type), hi = number_text(r.hi, type);
  if (r.hi == kInf) return std::string(r.lo_open ? "> " : ">= ") + lo;
  if (r.lo == -kInf) return std::string(r.hi_open ? "< " : "<= ") + hi;
  return std::string("in ") + (r.lo_open ? "(" : "[") + lo + ", " + hi + (r.hi_open ? ")" : "]");
}

const char* expected_text(Type type) {
  switch (type) {
    case Type::Int:
      return "an integer";
    case Type::Float:
      return "a number";
    case Type::Bool:
      return "a boolean";
    case Type::String:
      return "a string";
    case Type::Int3:
      return "an array of 3 integers";
    case Type::Float3:
      return "an array of 3 numbers";
    case Type::FloatList:
      return "an array of numbers";
    case Type::IntList:
      return "an array of integers";
  }
  return "?";
}

std::string list_text(const std::vector<double>& list, Type type) {
  std::string s = "[";
  for (std::size_t k = 0; k < list.size(); ++k) s += (k ? ", " : "") + number_text(list[k], type);
  return s + "]";
}

// One number: `type` is Int or Float (the element type for arrays).
bool read_number(Type type, const Range& range, const toml::node& n, Value& out, std::string& what) {
  if (auto i = n.value_exact<std::int64_t>()) {
    out.i = *i;
    out.x = static_cast<double>(*i);
  } else if (auto x = n.value_exact<double>(); x && type == Type::Float) {
    out.x = *x;
  } else {
    what = std::string("expected ") + expected_text(type) + ", got " + type_name(n);
    return false;
  }
  if (in_range(range, out.x)) return true;
  what = "must be " + range_text(range, type) + ", got " + number_text(out.x, type);
  return false;
}

// "'a', 'b' or 'c'"
std::string choice_text(const std::string& choices) {
  std::vector<std::string> words;
  for (std::size_t p = 0; p < choices.size();) {
    const std::size_t q = std::min(choices.find(' ', p), choices.size());
    words.push_back("'" + choices.substr(p, q - p) + "'");
    p = q + 1;
  }
  std::string t;
  for (std::size_t k = 0; k < words.size(); ++k) t += (k == 0 ? "" : k + 1 == words.size() ? " or " : ", ") + words[k];
  return t;
}

bool is_choice(const std::string& s, const std::string& choices) {
  return !s.empty() && s.find(' ') == std::string::npos && (" " + choices + " ").find(" " + s + " ") != std::string::npos;
}

std::string check_extra(Extra extra, const char* choices, Value& v, Type type) {
  switch (extra) {
    case Extra::None:
    case Extra::Kind:  // (the kinds are known to load_job, which checks them)
      return "";
    case Extra::Identifier:
      return is_identifier(v.s) ? "" : "must match [A-Za-z0-9._-]+, got '" + v.s + "'";
    case Extra::NotAllZero:
      return std::any_of(v.list.begin(), v.list.end(), [](double x) { return x != 0; }) ? "" : "must not be all zero";
    case Extra::GridRule: {
      const auto zeros = std::count(v.list.begin(), v.list.end(), 0.0);
      if (zeros == 0 || zeros == static_cast<long>(v.list.size())) return "";
      return "must be all 0 (automatic) or all >= 1, got " + list_text(v.list, type);
    }
    case Extra::Choice:
      return is_choice(v.s, choices) ? "" : "must be " + choice_text(choices) + ", got '" + v.s + "'";
  }
  return "";
}

// checkpoint.stop_at_steps: ascending, each once (the order in the file does not matter).
std::vector<std::int64_t> sorted_steps(const std::vector<double>& list) {
  std::vector<std::int64_t> steps(list.begin(), list.end());
  std::sort(steps.begin(), steps.end());
  steps.erase(std::unique(steps.begin(), steps.end()), steps.end());
  return steps;
}

}  // namespace

// The schema as one table, a row per key (check-sizes: table).
const std::vector<KeySpec<Job>>& job_keys() {
  using V = const Value&;
  static const std::vector<KeySpec<Job>> keys = {
      {"job", "name", Type::String, kAny, Need::Required, nullptr, [](Job& j, V v) { j.name = v.s; },
       Extra::Identifier},
      // default "run/<name>", set in job.cpp
      {"job", "output", Type::String, kAny, Need::Optional, nullptr, [](Job& j, V v) { j.output_dir = v.s; }},
      // required unless particles.start_from, checked in job.cpp
      {"particles", "count", Type::Int, R('[', 2, kInf, ')'), Need::Optional, nullptr,
       [](Job& j, V v) { j.particles.count = v.i; }},
      {"particles", "radius_mean", Type::Float, kPositive, Need::Optional, "1.0",
       [](Job& j, V v) { j.particles.radius_mean = v.x; }},
      {"particles", "polydispersity", Type::Float, R('[', 1, 10, ']'), Need::Optional, "1.0",
       [](Job& j, V v) { j.particles.polydispersity = v.x; }},
      {"particles", "density", Type::Float, kPositive, Need::Required, nullptr,
       [](Job& j, V v) { j.particles.density = v.x; }},
      {"particles", "seed", Type::Int, kNonNegative, Need::Optional, "1",
       [](Job& j, V v) { j.particles.seed = static_cast<std::uint64_t>(v.i); }},
      {"particles", "generator", Type::String, kAny, Need::Optional, "\"random\"",
       [](Job& j, V v) {
         j.particles.generator = v.s == "lattice" ? Job::Particles::Generator::Lattice : Job::Particles::Generator::Random;
       },
       Extra::Choice, "random lattice"},
      // resolved against the job file's directory in job.cpp
      {"particles", "start_from", Type::String, kAny, Need::Optional, nullptr,
       [](Job& j, V v) { j.particles.start_from = v.s; }},
      {"box", "aspect", Type::Float3, kPositive, Need::Optional, "[1.0, 1.0, 1.0]",
       [](Job& j, V v) { copy_list(j.box.aspect, v); }},
      {"contact", "model", Type::String, kAny, Need::Optional, "\"linear\"",
       [](Job& j, V v) {
         j.contact.law.model = v.s == "hertz_mindlin" ? contact::Model::HertzMindlin : contact::Model::Linear;
       },
       Extra::Choice, "linear hertz_mindlin"},
      // kn: required by the linear model; the other model's keys are refused (job.cpp check_contact_model)
      {"contact", "kn", Type::Float, kPositive, Need::Optional, nullptr, [](Job& j, V v) { j.contact.law.kn = v.x; }},
      {"contact", "kt", Type::Float, kNonNegative, Need::Optional, "0.0", [](Job& j, V v) { j.contact.law.kt = v.x; }},
      {"contact", "gamma_n", Type::Float, kNonNegative, Need::Optional, "0.0",
       [](Job& j, V v) { j.contact.law.gamma_n = v.x; }},
      {"contact", "gamma_t", Type::Float, kNonNegative, Need::Optional, "0.0",
       [](Job& j, V v) { j.contact.law.gamma_t = v.x; }},
      {"contact", "mu", Type::Float, kNonNegative, Need::Optional, "0.0", [](Job& j, V v) { j.contact.law.mu = v.x; }},
      {"contact", "youngs_modulus", Type::Float, kPositive, Need::Optional, nullptr,
       [](Job& j, V v) { j.contact.law.hertz.youngs = v.x; }},
      {"contact", "poisson_ratio", Type::Float, R('(', -1, 0.5, ')'), Need::Optional, nullptr,
       [](Job& j, V v) { j.contact.law.hertz.poisson = v.x; }},
      {"contact", "restitution", Type::Float, R('(', 0, 1, ']'), Need::Optional, nullptr,
       [](Job& j, V v) { j.contact.law.hertz.restitution = v.x; }},
      {"contact", "impact_speed", Type::Float, kPositive, Need::Optional, nullptr,
       [](Job& j, V v) { j.contact.impact_speed = v.x; }},
      // rolling and torsion resistance (either model; their rules in job.cpp check_rolling)
      {"contact", "rolling_stiffness", Type::Float, kPositive, Need::Optional, nullptr,
       [](Job& j, V v) { j.contact.law.rolling.kr = v.x; }},
      {"contact", "rolling_damping", Type::Float, kNonNegative, Need::Optional, "0.0",
       [](Job& j, V v) { j.contact.law.rolling.gamma_r = v.x; }},
      {"contact", "rolling_friction", Type::Float, kNonNegative, Need::Optional, nullptr,
       [](Job& j, V v) { j.contact.law.rolling.mu_r = v.x; }},
      {"contact", "torsion_stiffness", Type::Float, kPositive, Need::Optional, nullptr,
       [](Job& j, V v) { j.contact.law.rolling.ko = v.x; }},
      {"contact", "torsion_damping", Type::Float, kNonNegative, Need::Optional, "0.0",
       [](Job& j, V v) { j.contact.law.rolling.gamma_o = v.x; }},
      {"contact", "torsion_friction", Type::Float, kNonNegative, Need::Optional, nullptr,
       [](Job& j, V v) { j.contact.law.rolling.mu_o = v.x; }},
      {"contact", "kernel", Type::String, kAny, Need::Optional, "\"auto\"",
       [](Job& j, V v) { j.contact.general_kernel = v.s == "general"; }, Extra::Choice, "auto general"},
      {"damping", "translational", Type::Float, kNonNegative, Need::Optional, "0.0",
       [](Job& j, V v) { j.damping.translational = v.x; }},
      {"damping", "rotational", Type::Float, kNonNegative, Need::Optional, "0.0",
       [](Job& j, V v) { j.damping.rotational = v.x; }},
      // exactly one of dt and dt_over_tc, checked in job.cpp
      {"time", "dt", Type::Float, kPositive, Need::Optional, nullptr, [](Job& j, V v) { j.time.dt = v.x; }},
      {"time", "dt_over_tc", Type::Float, R('(', 0, 1, ']'), Need::Optional, nullptr,
       [](Job& j, V v) { j.time.dt_over_tc = v.x; }},
      {"time", "integrator", Type::String, kAny, Need::Optional, "\"predictor\"",
       [](Job& j, V v) { j.time.integrator = v.s == "half-step" ? Job::Time::Scheme::HalfStep : Job::Time::Scheme::Predictor; },
       Extra::Choice, "predictor half-step"},
      // default 0.2 * radius_mean and upper bound 2 * radius_mean, in job.cpp
      {"neighbors", "skin", Type::Float, kPositive, Need::Optional, nullptr,
       [](Job& j, V v) { j.neighbors.skin = v.x; }},
      {"decomposition", "kind", Type::String, kAny, Need::Optional, "\"grid\"",
       [](Job& j, V v) { j.decomposition.kind = v.s == "metis" ? Job::Decomposition::Kind::Metis : Job::Decomposition::Kind::Grid; },
       Extra::Choice, "grid metis"},
      {"decomposition", "rebalance", Type::Bool, kAny, Need::Optional, "true",
       [](Job& j, V v) { j.decomposition.rebalance = v.b; }},
      {"decomposition", "rebalance_threshold", Type::Float, R('[', 1, kInf, ')'), Need::Optional, "1.1",
       [](Job& j, V v) { j.decomposition.rebalance_threshold = v.x; }},
      {"decomposition", "grid", Type::Int3, R('[', 0, INT_MAX, ']'), Need::Optional, "[0, 0, 0]",
       [](Job& j, V v) { copy_list(j.decomposition.grid, v); }, Extra::GridRule},
      {"output", "every", Type::Int, R('[', 1, kInf, ')'), Need::Optional, "1000",
       [](Job& j, V v) { j.output.every = v.i; }},
      {"output", "polar_tau", Type::FloatList, R('[', 0, 1, ']'), Need::Optional, "[]",
       [](Job& j, V v) { j.output.polar_tau = v.list; }},
      {"output", "progress_seconds", Type::Float, kNonNegative, Need::Optional, "10.0",
       [](Job& j, V v) { j.output.progress_seconds = v.x; }},
      {"output", "timeseries", Type::Bool, kAny, Need::Optional, "true",
       [](Job& j, V v) { j.output.timeseries = v.b; }},
      {"output", "particle_files", Type::Bool, kAny, Need::Optional, "false",
       [](Job& j, V v) { j.output.particle_files = v.b; }},
      {"output", "snapshot_every", Type::Int, R('[', 0, kInf, ')'), Need::Optional, "0",
       [](Job& j, V v) { j.output.snapshot_every = v.i; }},
      {"checkpoint", "at_phase_end", Type::Bool, kAny, Need::Optional, "true",
       [](Job& j, V v) { j.checkpoint.at_phase_end = v.b; }},
      {"checkpoint", "every_steps", Type::Int, R('[', 0, kInf, ')'), Need::Optional, "0",
       [](Job& j, V v) { j.checkpoint.every_steps = v.i; }},
      {"checkpoint", "every_minutes", Type::Float, kNonNegative, Need::Optional, "0.0",
       [](Job& j, V v) { j.checkpoint.every_minutes = v.x; }},
      {"checkpoint", "keep", Type::Int, R('[', 1, kInf, ')'), Need::Optional, "2",
       [](Job& j, V v) { j.checkpoint.keep = v.i; }},
      {"checkpoint", "on_signal", Type::Bool, kAny, Need::Optional, "true",
       [](Job& j, V v) { j.checkpoint.on_signal = v.b; }},
      {"checkpoint", "stop_at_steps", Type::IntList, R('(', 0, kInf, ')'), Need::Optional, "[]",
       [](Job& j, V v) { j.checkpoint.stop_at_steps = sorted_steps(v.list); }},
      {"safety", "max_overlap", Type::Float, R('(', 0, 1, ']'), Need::Optional, "0.6",
       [](Job& j, V v) { j.safety.max_overlap = v.x; }},
      {"safety", "allow_unstable_dt", Type::Bool, kAny, Need::Optional, "false",
       [](Job& j, V v) { j.safety.allow_unstable_dt = v.b; }},
  };
  return keys;
}

// The keys of every phase; those of each kind are in its file (src/run/kinds/).
const std::vector<KeySpec<PhaseSpec>>& common_phase_keys() {
  using P = PhaseSpec&;
  using V = const Value&;
  static const std::vector<KeySpec<PhaseSpec>> keys = {
      {"phase", "name", Type::String, kAny, Need::Required, nullptr, [](P p, V v) { p.name = v.s; }, Extra::Identifier},
      {"phase", "kind", Type::String, kAny, Need::Required, nullptr, [](P p, V v) { p.kind = v.s; }, Extra::Kind},
      // default 0 = output.every
      {"phase", "output_every", Type::Int, R('[', 1, kInf, ')'), Need::Optional, nullptr,
       [](P p, V v) { p.output_every = v.i; }},
  };
  return keys;
}

const std::vector<std::string>& section_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& k : job_keys()) {
      if (v.empty() || v.back() != k.table) v.emplace_back(k.table);
    }
    return v;
  }();
  return names;
}

bool is_identifier(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(),
                                   [](unsigned char c) { return std::isalnum(c) || c == '.' || c == '_' || c == '-'; });
}

const char* type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "string";
    case toml::node_type::integer:
      return "integer";
    case toml::node_type::floating_point:
      return "float";
    case toml::node_type::boolean:
      return "boolean";
    case toml::node_type::array:
      return "array";
    case toml::node_type::table:
      return "table";
    case toml::node_type::date:
      return "date";
    case toml::node_type::time:
      return "time";
    case toml::node_type::date_time:
      return "date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

std::string number_text(double x, Type type) {
  char buf[32];
  if (type == Type::Int || type == Type::Int3 || type == Type::IntList) {
    std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(x));
  } else {
    std::snprintf(buf, sizeof buf, "%.15g", x);
  }
  return buf;
}

bool convert(Type type, const Range& range, Extra extra, const char* choices, const toml::node& node, Value& out,
             Problem& problem) {
  problem = {&node, "", ""};
  switch (type) {
    case Type::Int:
    case Type::Float:
      if (!read_number(type, range, node, out, problem.what)) return false;
      break;
    case Type::Bool:
    case Type::String:
      if (type == Type::Bool ? !node.is_boolean() : !node.is_string()) {
        problem.what = std::string("expected ") + expected_text(type) + ", got " + type_name(node);
        return false;
      }
      out.b = node.value_or(false);
      out.s = node.value_or(std::string());
      break;
    case Type::Int3:
    case Type::Float3:
    case Type::FloatList:
    case Type::IntList: {
      const toml::array* a = node.as_array();
      const bool fixed = type == Type::Int3 || type == Type::Float3;
      if (!a || (fixed && a->size() != 3)) {
        problem.what = std::string("expected ") + expected_text(type) + ", got " +
                       (a ? "an array of " + std::to_string(a->size()) : type_name(node));
        return false;
      }
      const Type element = type == Type::Int3 || type == Type::IntList ? Type::Int : Type::Float;
      for (std::size_t k = 0; k < a->size(); ++k) {
        Value v;
        if (!read_number(element, range, *a->get(k), v, problem.what)) {
          problem = {a->get(k), "[" + std::to_string(k) + "]", problem.what};
          return false;
        }
        out.list.push_back(v.x);
      }
      break;
    }
  }
  problem.what = check_extra(extra, choices, out, type);
  return problem.what.empty();
}

std::optional<toml::table> parse_value(const std::string& text) {
  try {
    return toml::parse("v = " + text);
  } catch (const toml::parse_error&) {
    return std::nullopt;
  }
}

}  // namespace pardem::io::schema
