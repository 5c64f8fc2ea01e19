// Text helpers of the job reader (suggestions for misspelt names) and the --set overrides, which
// edit the parsed TOML tree before it is checked.
#include <algorithm>

#include "job_context.hpp"

namespace pardem::io {

using namespace schema;

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
      diagonal = up;
    }
  }
  return row[b.size()];
}

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

bool contains(const std::vector<std::string>& v, const std::string& x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts(1);
  for (char ch : s) {
    if (ch == sep) {
      parts.emplace_back();
    } else {
      parts.back().push_back(ch);
    }
  }
  return parts;
}

std::vector<std::string> table_names() {
  std::vector<std::string> v = section_names();
  v.emplace_back("phase");
  return v;
}

// "unknown key (did you mean 'count'?)", or the known names when none is close.
std::string unknown(const char* what, const std::string& word, const std::vector<std::string>& known,
                    const char* known_what) {
  const std::string* best = nullptr;
  std::size_t best_distance = 3;
  for (const auto& k : known) {
    if (const auto d = edit_distance(word, k); d < best_distance) best = &k, best_distance = d;
  }
  const std::string head = std::string("unknown ") + what;
  if (best) return head + " (did you mean '" + *best + "'?)";
  return head + " (known " + known_what + ": " + join(known, ", ") + ")";
}

namespace {

std::vector<std::pair<std::string, toml::table*>> phases_by_name(toml::table& root) {
  std::vector<std::pair<std::string, toml::table*>> v;
  if (toml::array* a = root["phase"].as_array()) {
    for (auto& e : *a) {
      if (toml::table* t = e.as_table()) v.emplace_back((*t)["name"].value_or(std::string()), t);
    }
  }
  return v;
}

// The table that an override path ("contact.kn", "phase.load.period") sets a key in, created if
// it is a section missing from the file; nullptr (after reporting why) if there is none.
toml::table* override_table(Context& c, toml::table& root, const std::string& path,
                            const std::vector<std::string>& parts, const Loc& loc) {
  if (parts[0] == "phase") {
    if (parts.size() < 3) {
      c.report(loc, path, "expected phase.<name>.<key>");
      return nullptr;
    }
    const std::string name = path.substr(6, path.size() - 7 - parts.back().size());
    std::vector<std::string> names;
    for (const auto& [n, t] : phases_by_name(root)) {
      if (n == name) return t;
      names.push_back(n);
    }
    c.report(loc, "phase." + name, "no phase named '" + name + "' (phases: " + join(names, ", ") + ")");
    return nullptr;
  }
  if (parts.size() != 2) {
    c.report(loc, path, "expected section.key or phase.<name>.<key>");
    return nullptr;
  }
  if (!contains(section_names(), parts[0])) {
    c.report(loc, parts[0], unknown("table", parts[0], table_names(), "tables"));
    return nullptr;
  }
  if (!root.contains(parts[0])) root.insert(parts[0], toml::table{});
  return root[parts[0]].as_table();  // nullptr: not a table, reported when reading the section
}

}  // namespace

void apply_override(Context& c, toml::table& root, const std::string& arg) {
  const Loc loc = c.set_loc(arg);
  const auto eq = arg.find('=');
  const std::string path = arg.substr(0, eq);
  const auto parts = split(path, '.');
  if (eq == std::string::npos ||
      std::any_of(parts.begin(), parts.end(), [](const std::string& p) { return p.empty(); })) {
    c.report(loc, "", "malformed override, expected key.path=value");
    return;
  }
  toml::table* table = override_table(c, root, path, parts, loc);
  if (!table) return;
  const std::string& key = parts.back();
  const std::string text = arg.substr(eq + 1);
  if (const toml::node* old = table->get(key)) c.forget_origin(old);
  if (const auto doc = parse_value(text)) {
    table->insert_or_assign(key, *doc->get("v"));
  } else {
    table->insert_or_assign(key, text);  // not TOML: a bare word is a string
  }
  c.set_origin(table->get(key), arg);
}

}  // namespace pardem::io
