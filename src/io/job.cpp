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

#include "job_context.hpp"
#include "job_schema.hpp"
#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"
#include "pardem/io/input_file.hpp"
#include "petsc_options.hpp"

namespace pardem::io {

const char* phase_kind_name(PhaseKind k) {
  switch (k) {
    case PhaseKind::Gas:
      return "gas";
    case PhaseKind::Isotropic:
      return "isotropic";
    case PhaseKind::Relax:
      return "relax";
    case PhaseKind::Deform:
      return "deform";
    case PhaseKind::Minimize:
      return "minimize";
  }
  return "?";
}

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

// The phase rows whose kind mask `pick` accepts.
template <class Pick>
std::vector<const KeySpec<PhaseSpec>*> phase_specs(Pick pick) {
  std::vector<const KeySpec<PhaseSpec>*> v;
  for (const auto& s : phase_keys()) {
    if (pick(s.kinds)) v.push_back(&s);
  }
  return v;
}

Value default_value(const char* text, Type type) {
  Value v;
  Problem p;
  const auto doc = parse_value(text);
  if (!doc || !convert(type, kAny, Extra::None, *doc->get("v"), v, p)) {
    throw std::logic_error(std::string("job schema: bad default ") + text);
  }
  return v;
}

// Reads the keys that `specs` describe from `table` (nullptr if the table is absent).
template <class T>
void read_keys(Context& c, const std::string& prefix, const toml::table* table,
               const std::vector<const KeySpec<T>*>& specs, T& target) {
  for (const auto* s : specs) {
    const std::string path = prefix + "." + s->key;
    const toml::node* n = table ? table->get(s->key) : nullptr;
    if (!n) {
      if (s->need == Need::Required) c.report(c.locate(prefix), path, "required key is missing");
      if (s->def) s->set(target, default_value(s->def, s->type));
      continue;
    }
    c.set_given(path, *n);
    Value v;
    Problem p;
    if (convert(s->type, s->range, s->extra, *n, v, p)) {
      s->set(target, v);
    } else {
      c.report(c.at(*p.bad, n), path + p.suffix, p.what);
      c.set_bad(path);
    }
  }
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

void check_deform(Context& c, const std::string& label, PhaseSpec& p) {
  exactly_one(c, label, "volume_fraction_max", "strain_amplitude");
  const std::string end = label + ".tau_end";
  if (c.given(end) && c.valid(end) && c.valid(label + ".tau_begin") && p.tau_end <= p.tau_begin) {
    c.report(c.locate(end), end,
             "must be > tau_begin = " + number_text(p.tau_begin) + ", got " + number_text(p.tau_end));
  }
  p.duration = (p.tau_end - p.tau_begin) * p.period;
}

// The keys of the TAO solvers: petsc_options is solver settings only (petsc_options.cpp).
void check_tao_keys(Context& c, const std::string& label, const PhaseSpec& p) {
  const std::string options = label + ".petsc_options";
  for (const std::string& key : {options, label + ".solver_view"}) {
    if (c.given(key) && p.solver == "fire" && (key == options || p.solver_view))
      c.report(c.locate(key), key, "is read by the TAO solvers (lmvm, bncg) only; solver is 'fire'");
  }
  if (c.given(options) && c.valid(options))
    for (const std::string& why : petsc_option_problems(p.petsc_options)) c.report(c.locate(options), options, why);
}

PhaseSpec read_phase(Context& c, const toml::table& t, const std::string& label) {
  PhaseSpec p;
  p.line = static_cast<int>(t.source().begin.line);
  c.set_given(label, t);
  const auto any_kind = names_of(phase_specs([](unsigned) { return true; }));
  const auto kind = kind_from_name(t["kind"].value_or(std::string()));
  if (!kind) {
    // The kind itself is reported by read_keys; without it only the common keys can be read.
    check_keys(c, label, t, any_kind);
    read_keys(c, label, &t, phase_specs([](unsigned m) { return m == kAllKinds; }), p);
    return p;
  }
  const auto specs = phase_specs([&](unsigned m) { return (m & kind_bit(*kind)) != 0; });
  const auto takes = names_of(specs);
  check_keys(c, label, t, takes, any_kind,
             phase_title(label) + " is of kind '" + phase_kind_name(*kind) + "', which takes: " + join(takes, ", "));
  read_keys(c, label, &t, specs, p);
  if (*kind == PhaseKind::Deform) check_deform(c, label, p);
  if (*kind == PhaseKind::Minimize) check_tao_keys(c, label, p);
  return p;
}

void read_phases(Context& c, const toml::table& root, Job& job) {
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
    const PhaseSpec& p = job.phases.emplace_back(read_phase(c, t, label));
    if (!p.name.empty() && !first_line.emplace(p.name, p.line).second) {
      c.report(c.locate(label + ".name"), label + ".name",
               "duplicate phase name '" + p.name + "' (first at line " + std::to_string(first_line[p.name]) + ")");
    }
    if (i > 0 && p.kind == PhaseKind::Gas) {
      c.report(c.locate(label + ".kind"), label + ".kind",
               "a 'gas' phase must be the first phase (it creates the particles)");
    }
  }
}

// The particles come either from a gas phase (count, radius_mean, polydispersity) or from a file.
void check_particles(Context& c, Job& job) {
  const auto gas =
      std::find_if(job.phases.begin(), job.phases.end(), [](const PhaseSpec& p) { return p.kind == PhaseKind::Gas; });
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
  for (const std::string key : {"count", "radius_mean", "polydispersity"}) {
    const std::string path = "particles." + key;
    if (c.given(path)) c.report(c.locate(path), path, "'" + key + "' and 'start_from' are exclusive");
  }
  if (has_gas) {
    c.report(c.locate("particles.start_from"), "particles.start_from",
             "cannot be combined with the 'gas' phase '" + gas->name + "' (line " + std::to_string(gas->line) +
                 "), which creates the particles");
  }
  std::filesystem::path f(job.particles.start_from);
  if (f.is_relative()) f = std::filesystem::path(job.file).parent_path() / f;
  job.particles.start_from = f.lexically_normal().string();
}

// A minimize phase minimises the frictionless elastic energy: with friction the tangential springs
// would make the forces path-dependent (no energy to minimise). Prepare with mu = 0, then start
// the frictional job from its checkpoint (docs/jamming.md).
void check_minimize(Context& c, const Job& job) {
  if (!(job.contact.mu > 0)) return;
  for (std::size_t i = 0; i < job.phases.size(); ++i) {
    const PhaseSpec& p = job.phases[i];
    if (p.kind != PhaseKind::Minimize) continue;
    const std::string label = p.name.empty() ? "phase[" + std::to_string(i) + "]" : "phase." + p.name;
    c.report(c.locate(label + ".kind"), label + ".kind",
             "a 'minimize' phase needs contact.mu = 0 (it minimises the frictionless elastic energy), got "
             "contact.mu = " +
                 number_text(job.contact.mu) + " (" + c.locate("contact.mu").prefix +
                 "contact.mu); prepare with mu = 0 and start the frictional job from its checkpoint");
  }
}

// Rules between keys, and the defaults that depend on other keys.
void check_combinations(Context& c, Job& job) {
  check_particles(c, job);
  exactly_one(c, "time", "dt", "dt_over_tc");
  if (job.contact.mu > 0 && !(job.contact.kt > 0) && c.valid("contact.kt")) {
    c.report(
        c.locate("contact.kt"), "contact.kt",
        "must be > 0 when contact.mu > 0 (friction needs a tangential spring), got " + number_text(job.contact.kt));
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
  check_minimize(c, job);
  // (The rebalance keys are ignored by the grid: a job can switch kinds with --set alone.)
  if (job.decomposition.kind == "metis" && c.given("decomposition.grid"))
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

Job load_job(const std::string& path, const std::vector<std::string>& overrides) {
  Job job;
  job.file = path;
  job.overrides = overrides;
  job.text = read_text(path);
  toml::table root = parse_text(job.text, path);
  Context c(path, overrides);
  for (const auto& arg : overrides) apply_override(c, root, arg);
  read_sections(c, root, job);
  read_phases(c, root, job);
  check_combinations(c, job);
  c.fill_where(job);
  c.throw_if_any();
  return job;
}

}  // namespace pardem::io
