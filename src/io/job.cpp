// load_job(): parse, apply --set overrides, then check every key against the schema
// (job_schema.cpp) and the rules that involve several keys. All problems are collected first so
// that one run reports everything wrong with a job file.
#include "pardem/io/job.hpp"

#include <unistd.h>

#include <algorithm>
#include <climits>
#include <filesystem>
#include <map>
#include <tuple>

#include "job_contact.hpp"
#include "job_context.hpp"
#include "job_schema.hpp"
#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/io/input_file.hpp"

namespace pardem::io {

std::string Job::locate(const std::string& key) const {
  const auto it = where.find(key);
  return (it != where.end() ? it->second : file) + ": " + key;
}

namespace {

using namespace schema;

template <class T>
std::vector<std::string> names_of(const std::vector<const KeySpec<T>*>& specs) {
  std::vector<std::string> names;
  for (const auto* s : specs) {
    if (std::find(names.begin(), names.end(), s->key) == names.end()) names.emplace_back(s->key);
  }
  return names;
}

std::vector<const KeySpec<Job>*> section_specs(const std::string& section) {
  std::vector<const KeySpec<Job>*> v;
  for (const auto& s : job_keys()) {
    if (section == s.table) v.push_back(&s);
  }
  return v;
}

Value default_value(const char* text, Type type) {
  Value v;
  Problem p;
  const auto doc = parse_value(text);
  if (!doc || !convert(type, kAny, Extra::None, nullptr, *doc->get("v"), v, p)) {
    throw std::logic_error(std::string("job schema: bad default ") + text);
  }
  return v;
}

// Reads the key of row `s` (a KeySpec or a PhaseKey) from `table` (nullptr if the table is
// absent) and hands its value, or its default, to `store`.
template <class Row, class Store>
void read_key(Context& c, const std::string& prefix, const toml::table* table, const Row& s, Store store) {
  const std::string path = prefix + "." + s.key;
  const toml::node* n = table ? table->get(s.key) : nullptr;
  if (!n) {
    if (s.need == Need::Required) c.report(c.locate(prefix), path, "required key is missing");
    if (s.def) store(default_value(s.def, s.type));
    return;
  }
  c.set_given(path, *n);
  Value v;
  Problem p;
  if (convert(s.type, s.range, s.extra, s.choices, *n, v, p)) {
    store(v);
  } else {
    c.report(c.at(*p.bad, n), path + p.suffix, p.what);
    c.set_bad(path);
  }
}

template <class T>
void read_keys(Context& c, const std::string& prefix, const toml::table* table,
               const std::vector<const KeySpec<T>*>& specs, T& target) {
  for (const auto* s : specs) read_key(c, prefix, table, *s, [&](const Value& v) { s->set(target, v); });
}

// Reports each key of `t` not in `known`: with `elsewhere_why` if it is in `elsewhere` (a key of
// another phase kind), else as unknown.
void check_keys(Context& c, const std::string& prefix, const toml::table& t, const std::vector<std::string>& known,
                const std::vector<std::string>& elsewhere = {}, const std::string& elsewhere_why = "") {
  for (const auto& [k, v] : t) {
    const std::string key(k.str());
    if (contains(known, key)) continue;
    c.report(c.at_key(k, v), prefix + "." + key, contains(elsewhere, key) ? elsewhere_why : unknown("key", key, known));
  }
}

void read_sections(Context& c, const toml::table& root, Job& job) {
  const std::vector<std::string> tables = table_names();
  for (const auto& [k, n] : root) {
    const std::string key(k.str());
    if (!contains(tables, key)) {
      c.report(c.at_key(k, n), key, unknown(n.is_table() ? "table" : "key", key, tables, "tables"));
    }
  }
  for (const auto& section : section_names()) {
    const toml::node* n = root.get(section);
    const toml::table* t = n ? n->as_table() : nullptr;
    if (n && !t) {
      c.report(c.at(*n), section, std::string("expected a table, got ") + type_name(*n));
      continue;
    }
    const auto specs = section_specs(section);
    if (t) {
      c.set_given(section, *t);
      check_keys(c, section, *t, names_of(specs));
    }
    read_keys(c, section, t, specs, job);
  }
}

// Reports a problem unless exactly one of `table`.a and `table`.b is given.
void exactly_one(Context& c, const std::string& table, const std::string& a, const std::string& b) {
  const bool has_a = c.given(table + "." + a), has_b = c.given(table + "." + b);
  if (has_a != has_b) return;
  c.report(has_a ? c.locate(table + "." + b) : c.locate(table), table,
           "exactly one of '" + a + "' and '" + b + "' is required" + (has_a ? ", got both" : ""));
}

// Key path of a phase: "phase.<name>" when it has a valid name, else "phase[<index>]".
std::string phase_label(const toml::table& t, std::size_t index) {
  const auto name = t["name"].value<std::string>();
  return name && is_identifier(*name) ? "phase." + *name : "phase[" + std::to_string(index) + "]";
}

// The phase as messages name it: "phase 'load'", or "phase[3]".
std::string phase_title(const std::string& label) {
  const std::string named = "phase.";
  return label.compare(0, named.size(), named) == 0 ? "phase '" + label.substr(named.size()) + "'" : label;
}

// A kind's rules, reported against this phase's keys.
class ContextChecks : public PhaseChecks {
 public:
  ContextChecks(Context& c, std::string label) : c_(c), label_(std::move(label)) {}
  bool given(const std::string& key) const override { return c_.given(label_ + "." + key) != nullptr; }
  bool valid(const std::string& key) const override { return c_.valid(label_ + "." + key); }
  void report(const std::string& key, const std::string& why) override {
    const std::string path = key.empty() ? label_ : label_ + "." + key;
    c_.report(c_.locate(path), path, why);
  }
  void report_phase(const std::string& key, const std::string& why) override {
    c_.report(c_.locate(key.empty() ? label_ : label_ + "." + key), label_, why);
  }

 private:
  Context& c_;
  std::string label_;
};

const PhaseKindInfo* find_kind(const PhaseKindTable& kinds, const std::string& name) {
  for (const PhaseKindInfo* k : kinds)
    if (k->name == name) return k;
  return nullptr;
}

std::vector<std::string> kind_names(const PhaseKindTable& kinds) {
  std::vector<std::string> names;
  for (const PhaseKindInfo* k : kinds) names.push_back(k->name);
  return names;
}

// Every key some phase kind takes (to tell "of another kind" from "unknown").
std::vector<std::string> any_kind_keys(const PhaseKindTable& kinds) {
  std::vector<std::string> names;
  for (const auto& s : common_phase_keys()) names.emplace_back(s.key);
  for (const PhaseKindInfo* k : kinds)
    for (const PhaseKey& row : k->keys)
      if (!contains(names, row.key)) names.emplace_back(row.key);
  return names;
}

std::vector<const KeySpec<PhaseSpec>*> common_specs() {
  std::vector<const KeySpec<PhaseSpec>*> v;
  for (const auto& s : common_phase_keys()) v.push_back(&s);
  return v;
}

PhaseSpec read_phase(Context& c, const toml::table& t, const std::string& label, const PhaseKindTable& kinds) {
  PhaseSpec p;
  p.line = static_cast<int>(t.source().begin.line);
  c.set_given(label, t);
  read_keys(c, label, &t, common_specs(), p);
  const PhaseKindInfo* kind = find_kind(kinds, p.kind);
  if (!kind) {
    // Without a kind only the common keys can be read.
    if (c.valid(label + ".kind") && c.given(label + ".kind"))
      c.report(c.locate(label + ".kind"), label + ".kind",
               "must be one of " + join(kind_names(kinds), ", ") + ", got '" + p.kind + "'");
    check_keys(c, label, t, any_kind_keys(kinds));
    return p;
  }
  std::vector<std::string> takes;
  for (const auto& s : common_phase_keys()) takes.emplace_back(s.key);
  for (const PhaseKey& row : kind->keys)
    if (!contains(takes, row.key)) takes.emplace_back(row.key);
  check_keys(c, label, t, takes, any_kind_keys(kinds),
             phase_title(label) + " is of kind '" + kind->name + "', which takes: " + join(takes, ", "));
  for (const PhaseKey& row : kind->keys)
    read_key(c, label, &t, row, [&](const Value& v) { p.values[row.key] = v; });
  if (kind->check) {
    ContextChecks checks(c, label);
    kind->check(checks, p);
  }
  return p;
}

void read_phases(Context& c, const toml::table& root, Job& job, const PhaseKindTable& kinds) {
  const toml::node* n = root.get("phase");
  const toml::array* a = n ? n->as_array() : nullptr;
  if (!n || (a && a->empty())) {
    c.report(n ? c.at(*n) : c.file_loc(), "phase", "at least one [[phase]] table is required");
    return;
  }
  if (!a || !a->is_array_of_tables()) {
    c.report(c.at(*n), "phase", std::string("expected an array of tables ([[phase]]), got ") + type_name(*n));
    return;
  }
  std::map<std::string, int> first_line;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::table& t = *a->get(i)->as_table();
    const std::string label = phase_label(t, i);
    const PhaseSpec& p = job.phases.emplace_back(read_phase(c, t, label, kinds));
    if (!p.name.empty() && !first_line.emplace(p.name, p.line).second) {
      c.report(c.locate(label + ".name"), label + ".name",
               "duplicate phase name '" + p.name + "' (first at line " + std::to_string(first_line[p.name]) + ")");
    }
    const PhaseKindInfo* kind = find_kind(kinds, p.kind);
    if (i > 0 && kind && kind->creates_particles) {
      c.report(c.locate(label + ".kind"), label + ".kind",
               "a '" + kind->name + "' phase must be the first phase (it creates the particles)");
    }
  }
}

// The particles come either from a gas phase (count, radius_mean, polydispersity) or from a file.
void check_particles(Context& c, Job& job, const PhaseKindTable& kinds) {
  const auto gas = std::find_if(job.phases.begin(), job.phases.end(), [&](const PhaseSpec& p) {
    const PhaseKindInfo* k = find_kind(kinds, p.kind);
    return k && k->creates_particles;
  });
  const bool has_gas = gas != job.phases.end();
  if (!c.given("particles.start_from")) {
    if (has_gas && !c.given("particles.count")) {
      c.report(c.locate("particles"), "particles.count", "required key is missing (or give 'start_from')");
    }
    if (!has_gas && !job.phases.empty()) {
      c.report(c.locate("particles"), "particles.start_from",
               "required key is missing (there is no 'gas' phase to create the particles)");
    }
    return;
  }
  for (const std::string key : {"count", "radius_mean", "polydispersity", "generator"}) {
    const std::string path = "particles." + key;
    if (c.given(path)) c.report(c.locate(path), path, "'" + key + "' and 'start_from' are exclusive");
  }
  if (has_gas) {
    c.report(c.locate("particles.start_from"), "particles.start_from",
             "cannot be combined with the '" + gas->kind + "' phase '" + gas->name + "' (line " + std::to_string(gas->line) +
                 "), which creates the particles");
  }
  std::filesystem::path f(job.particles.start_from);
  if (f.is_relative()) f = std::filesystem::path(job.file).parent_path() / f;
  job.particles.start_from = f.lexically_normal().string();
}

// A minimize phase minimises the frictionless elastic energy: with friction the tangential springs
// would make the forces path-dependent (no energy to minimise). Prepare with mu = 0, then start
// the frictional job from its checkpoint (docs/jamming.md).
void check_frictionless(Context& c, const Job& job, const PhaseKindTable& kinds) {
  if (!(job.contact.law.mu > 0)) return;
  for (std::size_t i = 0; i < job.phases.size(); ++i) {
    const PhaseSpec& p = job.phases[i];
    const PhaseKindInfo* k = find_kind(kinds, p.kind);
    if (!k || !k->frictionless) continue;
    const std::string label = p.name.empty() ? "phase[" + std::to_string(i) + "]" : "phase." + p.name;
    c.report(c.locate(label + ".kind"), label + ".kind",
             "a '" + p.kind + "' phase needs contact.mu = 0 (it minimises the frictionless elastic energy), got "
             "contact.mu = " +
                 number_text(job.contact.law.mu) + " (" + c.locate("contact.mu").prefix +
                 "contact.mu); prepare with mu = 0 and start the frictional job from its checkpoint");
  }
}

// Rules between keys, and the defaults that depend on other keys.
void check_combinations(Context& c, Job& job, const PhaseKindTable& kinds) {
  check_particles(c, job, kinds);
  check_contact_model(c, job, kinds);
  check_rolling(c, job);
  exactly_one(c, "time", "dt", "dt_over_tc");
  if (job.contact.law.model == contact::Model::Linear && job.contact.law.mu > 0 && !(job.contact.law.kt > 0) &&
      c.valid("contact.kt")) {
    c.report(
        c.locate("contact.kt"), "contact.kt",
        "must be > 0 when contact.mu > 0 (friction needs a tangential spring), got " + number_text(job.contact.law.kt));
  }
  const double r = job.particles.radius_mean;
  if (!c.given("neighbors.skin")) {
    job.neighbors.skin = 0.2 * r;  // the fastest skin measured (docs/accuracy.md)
  } else if (c.valid("neighbors.skin") && c.valid("particles.radius_mean") && job.neighbors.skin > 2 * r) {
    c.report(
        c.locate("neighbors.skin"), "neighbors.skin",
        "must be <= 2 * particles.radius_mean = " + number_text(2 * r) + ", got " + number_text(job.neighbors.skin));
  }
  if (!c.given("job.output")) job.output_dir = "run/" + job.name;
  if (job.name == "." || job.name == "..")
    c.report(c.locate("job.name"), "job.name", "must not be '.' or '..' (the default output folder is run/<name>)");
  check_frictionless(c, job, kinds);
  // (The rebalance keys are ignored by the grid: a job can switch kinds with --set alone.)
  if (job.decomposition.kind == Job::Decomposition::Kind::Metis && c.given("decomposition.grid"))
    c.report(c.locate("decomposition.grid"), "decomposition.grid",
             "is for kind = 'grid' (this job has kind = 'metis')");
}

// A regular file of at most 1 MiB: a device or a pipe given as the job would be read without
// end (or wait for a writer).
std::string read_text(const std::string& path) {
  constexpr std::size_t kMaxJobBytes = 1 << 20;
  std::string why;
  const int fd = open_input(path, why);
  if (fd < 0) throw JobError(path + ": cannot open job file" + (why == "no such file" ? "" : ": " + why));
  std::string text;
  char buffer[65536];
  for (ssize_t n; text.size() <= kMaxJobBytes && (n = read(fd, buffer, sizeof buffer)) > 0;)
    text.append(buffer, static_cast<std::size_t>(n));
  close(fd);
  if (text.size() > kMaxJobBytes)
    throw JobError(path +
                   format(": cannot read job file: more than %zu bytes (a job file is at most 1 MiB)", kMaxJobBytes));
  return text;
}

toml::table parse_text(const std::string& text, const std::string& path) {
  try {
    return toml::parse(std::string_view(text), std::string_view(path));
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw JobError(path + ":" + std::to_string(b.line) + ":" + std::to_string(b.column) +
                   ": TOML syntax error: " + std::string(e.description()));
  }
}

}  // namespace

Job load_job(const std::string& path, const std::vector<std::string>& overrides, const PhaseKindTable& kinds) {
  Job job;
  job.file = path;
  job.overrides = overrides;
  job.text = read_text(path);
  toml::table root = parse_text(job.text, path);
  Context c(path, overrides);
  for (const auto& arg : overrides) apply_override(c, root, arg);
  read_sections(c, root, job);
  read_phases(c, root, job, kinds);
  check_combinations(c, job, kinds);
  c.fill_where(job);
  c.throw_if_any();
  return job;
}

}  // namespace pardem::io
