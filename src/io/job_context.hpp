#pragma once
// The problems found while reading a job file, with where each one is (file, line, column, or
// the --set argument that made the value), collected so that one run reports them all.
// Private to io/ (job.cpp).
#include <algorithm>
#include <climits>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "job_schema.hpp"
#include "pardem/core/error.hpp"
#include "pardem/io/job.hpp"

namespace pardem::io {

using namespace schema;

// Where a problem is: its message prefix, and a position to sort the report by.
struct Loc {
  std::string prefix;  // "file:line:column: ", "file:line: ", "file: " or "--set arg: "
  int line = 0, column = 0;
};

// Collects problems, and knows where each node came from and which keys were given.
class Context {
 public:
  Context(std::string file, const std::vector<std::string>& overrides)
      : file_(std::move(file)), overrides_(overrides) {}

  Loc file_loc() const { return {file_ + ": "}; }
  // After the file's problems, in the order of the arguments.
  Loc set_loc(const std::string& arg) const {
    const auto k = std::find(overrides_.begin(), overrides_.end(), arg) - overrides_.begin();
    return {"--set " + arg + ": ", INT_MAX, static_cast<int>(k)};
  }

  // `owner` is the key's value when `n` is one of its array elements.
  Loc at(const toml::node& n, const toml::node* owner = nullptr) const {
    const auto o = origin_.find(owner ? owner : &n);
    if (o != origin_.end()) return set_loc(o->second);
    const int line = static_cast<int>(n.source().begin.line);
    const int column = static_cast<int>(n.source().begin.column);
    if (line == 0) return file_loc();
    const std::string l = file_ + ":" + std::to_string(line);
    if (n.is_table()) return {l + ": ", line};  // a table is named by its header line
    return {l + ":" + std::to_string(column) + ": ", line, column};
  }
  Loc at_key(const toml::key& k, const toml::node& value) const {
    if (origin_.count(&value) || k.source().begin.line == 0) return at(value);
    const int line = static_cast<int>(k.source().begin.line);
    const int column = static_cast<int>(k.source().begin.column);
    return {file_ + ":" + std::to_string(line) + ":" + std::to_string(column) + ": ", line, column};
  }
  // The given key or table at `path`, else the nearest given table around it, else the file.
  Loc locate(std::string path) const {
    for (;;) {
      if (const toml::node* n = given(path)) return at(*n);
      const auto dot = path.rfind('.');
      if (dot == std::string::npos) return file_loc();
      path.resize(dot);
    }
  }

  void report(const Loc& loc, const std::string& path, const std::string& what) {
    issues_.push_back({loc, loc.prefix + (path.empty() ? "" : path + ": ") + what});
  }
  void set_given(const std::string& path, const toml::node& n) { given_[path] = &n; }
  const toml::node* given(const std::string& path) const {
    const auto it = given_.find(path);
    return it == given_.end() ? nullptr : it->second;
  }
  void set_bad(const std::string& path) { bad_.push_back(path); }
  bool valid(const std::string& path) const { return std::find(bad_.begin(), bad_.end(), path) == bad_.end(); }
  void set_origin(const toml::node* n, const std::string& arg) { origin_[n] = arg; }
  void forget_origin(const toml::node* n) { origin_.erase(n); }

  void fill_where(Job& job) const {
    for (const auto& [path, n] : given_) {
      const auto line = n->source().begin.line;
      job.where[path] = origin_.count(n) ? "--set" : line > 0 ? file_ + ":" + std::to_string(line) : file_;
    }
  }
  void throw_if_any() {
    if (issues_.empty()) return;
    std::stable_sort(issues_.begin(), issues_.end(), [](const Issue& a, const Issue& b) {
      return std::tie(a.loc.line, a.loc.column) < std::tie(b.loc.line, b.loc.column);
    });
    std::string all;
    for (const Issue& i : issues_) all += (all.empty() ? "" : "\n") + i.text;
    throw JobError(all);
  }

 private:
  struct Issue {
    Loc loc;
    std::string text;
  };
  std::string file_;
  const std::vector<std::string>& overrides_;
  std::vector<Issue> issues_;
  std::map<std::string, const toml::node*> given_;   // key path -> node, as given
  std::vector<std::string> bad_;                     // key paths whose value was rejected
  std::map<const toml::node*, std::string> origin_;  // node -> the --set argument that made it
};

// Text helpers (job_overrides.cpp).
std::size_t edit_distance(const std::string& a, const std::string& b);
std::string join(const std::vector<std::string>& v, const char* sep);
bool contains(const std::vector<std::string>& v, const std::string& x);
std::vector<std::string> split(const std::string& s, char sep);
std::vector<std::string> table_names();
// "unknown <what> '<word>'" with the nearest known name as a suggestion and the known list.
std::string unknown(const char* what, const std::string& word, const std::vector<std::string>& known,
                    const char* known_what = "keys");

// Applies one --set argument "key.path=value" to the parsed job (problems go to c).
void apply_override(Context& c, toml::table& root, const std::string& arg);

}  // namespace pardem::io
