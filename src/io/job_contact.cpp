// The rules between the contact law's keys (job_contact.hpp).
#include "job_contact.hpp"

#include <algorithm>
#include <string>
#include <vector>

namespace pardem::io {

// Each model's keys: those it needs are required, the other model's are refused (a kn given to a
// Hertz-Mindlin job would silently do nothing). Hertz-Mindlin takes its density from particles.
void check_contact_model(Context& c, Job& job, const PhaseKindTable& kinds) {
  if (!c.valid("contact.model")) return;  // (an unknown model is reported as such, not as its keys)
  const bool hertz = job.contact.law.model == contact::Model::HertzMindlin;
  const char* model = hertz ? "\"hertz_mindlin\"" : "\"linear\"";
  const std::vector<std::string> linear_keys{"kn", "kt", "gamma_n", "gamma_t"};
  const std::vector<std::string> hertz_keys{"youngs_modulus", "poisson_ratio", "restitution", "impact_speed"};
  for (const std::string& k : hertz ? hertz_keys : std::vector<std::string>{"kn"})
    if (!c.given("contact." + k))
      c.report(c.locate("contact"), "contact." + k, std::string("required key is missing (contact.model = ") + model + ")");
  for (const std::string& k : hertz ? linear_keys : hertz_keys)
    if (c.given("contact." + k))
      c.report(c.locate("contact." + k), "contact." + k,
               std::string("is not a key of contact.model = ") + model + " (its keys: " +
                   (hertz ? "youngs_modulus, poisson_ratio, restitution, impact_speed, mu"
                          : "kn, kt, gamma_n, gamma_t, mu") +
                   ")");
  if (!hertz) return;
  job.contact.law.hertz.density = job.particles.density;
  // The minimiser's step and energy floor are scaled by the linear kn (run/engine_objective.cpp).
  for (std::size_t i = 0; i < job.phases.size(); ++i) {
    const PhaseSpec& p = job.phases[i];
    const auto k = std::find_if(kinds.begin(), kinds.end(), [&](const PhaseKindInfo* x) { return x->name == p.kind; });
    if (k == kinds.end() || !(*k)->frictionless) continue;
    const std::string label = p.name.empty() ? "phase[" + std::to_string(i) + "]" : "phase." + p.name;
    c.report(c.locate(label + ".kind"), label + ".kind",
             "a '" + p.kind + "' phase needs contact.model = \"linear\" (its step and energy floor are scaled by kn)");
  }
}

// Rolling and torsion resistance: each spring with its limit (a spring without one would hold any
// torque; a limit without a spring does nothing), and friction on (their stage follows the
// tangential one, and mu = 0 switches rotation off).
void check_rolling(Context& c, const Job& job) {
  for (const char* what : {"rolling", "torsion"}) {
    const std::string k = std::string("contact.") + what + "_stiffness", f = std::string("contact.") + what + "_friction";
    const std::string d = std::string("contact.") + what + "_damping";
    const bool has_k = c.given(k) != nullptr, has_f = c.given(f) != nullptr;
    if (has_k != has_f)
      c.report(c.locate(has_k ? k : f), has_k ? k : f,
               std::string("needs ") + (has_k ? f : k) + " too (a " + what + " spring and its limit come together)");
    if (c.given(d) && !has_k) c.report(c.locate(d), d, "needs " + k + " (a dashpot of the " + what + " spring)");
    if ((has_k || has_f) && !(job.contact.law.mu > 0) && c.valid("contact.mu"))
      c.report(c.locate(has_k ? k : f), has_k ? k : f,
               std::string("needs contact.mu > 0 (the ") + what + " resistance acts on rotations, off at mu = 0)");
  }
}

}  // namespace pardem::io
