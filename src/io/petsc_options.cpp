#include "pardem/io/petsc_options.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <regex>

namespace pardem::io {

namespace {

// The accepted option names (lower case, whole name): what tunes lmvm, bncg and their line
// search. Everything else is refused; docs/job-file.md lists the same patterns.
const char* const kAccepted[] = {
    "-tao_ls_type",
    "-tao_ls_(ftol|gtol|rtol|stepmin|stepmax|stepinit|max_funcs)",
    "-tao_ls_(armijo|owarmijo)_(alpha|beta|beta_inf|sigma|memory_size|nondescending|reference_policy|"
    "replacement_policy)",
    "-tao_lmvm_recycle",
    "-tao_lmvm_mat_type",
    "-tao_lmvm_mat_lmvm_[a-z0-9_]+",
    "-tao_bncg_(?!mat_)[a-z0-9_]+",
    "-tao_bncg_mat_type",
    "-tao_bncg_mat_lmvm_[a-z0-9_]+",
    "-tao_recycle_history",
};

struct Family {
  const char* pattern;
  const char* why;
};

// Refused whatever their prefix (checked first: "-tao_lmvm_mat_view" names a viewer).
const Family kNever[] = {
    {"-(start_in_debugger|stop_for_debugger|on_error_attach_debugger|debugger.*|debug_terminal|display|python.*)",
     "starts a program (a debugger)"},
    {"-(on_error_.*|no_signal_handler|fp_trap.*|error_output_.*|check_pointer_intensity|signal.*|skip_petscrc|"
     "petsc_ci.*)",
     "changes PETSc's error handling"},
    {"-prefix_(push|pop)", "renames the options that follow it"},
    {".*(view|monitor|draw|dump|trace|socket|saws|converged_reason|_file|_log).*|"
     "-(log|history|options|malloc|info|help|objects|memory).*",
     "opens, writes or reads a file or a viewer"},
};

// Refused with a reason of their own (not in kAccepted either).
const Family kOurs[] = {
    {"-tao_(max_it|max_funcs|gatol|grtol|gttol|fmin|steptol|catol|crtol)",
     "is a stopping test (the phase's force_tolerance, max_iterations and energy_floor decide when a solve stops)"},
    {"-tao_type", "sets the solver (the phase's key 'solver' does)"},
};

bool matches(const char* pattern, const std::string& name) {
  // (std::regex is slow to build, and the tables are small: each pattern is built once.)
  static std::vector<std::pair<const char*, std::regex>> built;
  auto it = std::find_if(built.begin(), built.end(), [&](const auto& b) { return b.first == pattern; });
  if (it == built.end()) it = built.insert(built.end(), {pattern, std::regex(pattern)});
  return std::regex_match(name, it->second);
}

// As PetscOptionsValidKey: '-' (or "--") and a letter, and not a number such as -inf.
bool is_option(const std::string& w) {
  if (w.size() < 2 || w[0] != '-') return false;
  const std::size_t at = w[1] == '-' ? 1 : 0;
  if (w.size() < at + 2 || !std::isalpha(static_cast<unsigned char>(w[at + 1]))) return false;
  char* end = nullptr;
  std::strtod(w.c_str() + at, &end);
  return end == w.c_str() + at || *end == '_' || std::isalnum(static_cast<unsigned char>(*end));
}

// "" if the option `name` (lower case, one leading '-') is a solver setting, else why not.
std::string refusal(const std::string& name) {
  for (const Family& f : kNever)
    if (matches(f.pattern, name)) return f.why;
  for (const char* a : kAccepted)
    if (matches(a, name)) return "";
  for (const Family& f : kOurs)
    if (matches(f.pattern, name)) return f.why;
  return "is not a solver setting";
}

// A value: a word or a number ("more-thuente", "1e-3", "true"), never a path or viewer spec.
bool plain_value(const std::string& v) {
  return std::all_of(v.begin(), v.end(),
                     [](unsigned char c) { return std::isalnum(c) || c == '_' || c == '.' || c == '+' || c == '-'; });
}

std::vector<std::string> words_of(const std::string& s) {
  std::vector<std::string> words;
  std::size_t k = 0;
  while (k < s.size()) {
    const std::size_t end = std::min(s.find(' ', k), s.size());
    if (end > k) words.push_back(s.substr(k, end - k));
    k = end + 1;
  }
  return words;
}

}  // namespace

std::vector<std::string> petsc_option_problems(const std::string& options) {
  const char* tail =
      "; petsc_options takes solver settings only: -tao_ls_*, -tao_lmvm_*, -tao_bncg_* (docs/job-file.md)";
  // PETSc splits at spaces only, and strips quotes: anything else could hide an option from us.
  if (!std::all_of(options.begin(), options.end(), [](unsigned char c) { return c >= 0x20 && c < 0x7f; }) ||
      options.find_first_of("\"'") != std::string::npos)
    return {
        "must be options and values separated by spaces (no quotes, tabs, line breaks or other control "
        "characters)"};
  std::vector<std::string> problems;
  const std::vector<std::string> words = words_of(options);
  for (std::size_t k = 0; k < words.size(); ++k) {
    const std::string& w = words[k];
    if (!is_option(w)) {
      problems.push_back("'" + w + "' is not an option (an option starts with '-' and a letter)");
      continue;
    }
    std::string name = w.substr(w[1] == '-' ? 1 : 0);
    std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
    const bool valued = k + 1 < words.size() && !is_option(words[k + 1]);
    const std::string why = refusal(name);
    if (!why.empty()) {
      const bool view = name == "-tao_view";
      problems.push_back(
          "'" + w + "' is refused: it " + why + tail +
          (view ? "; the phase's solver_view = true writes the solver's view to the output folder" : ""));
    } else if (valued && !plain_value(words[k + 1])) {
      problems.push_back("'" + w + " " + words[k + 1] + "': the value of an option must be a word or a number" + tail);
    }
    if (valued) ++k;
  }
  return problems;
}

}  // namespace pardem::io
