// The accessors of a phase's values and the rules every kind's check can use (io/phase_kind.hpp).
#include <algorithm>

#include "pardem/io/job.hpp"
#include "pardem/io/phase_kind.hpp"

namespace pardem::io {

namespace {
const schema::Value* find_value(const PhaseSpec& p, const std::string& key) {
  const auto it = p.values.find(key);
  return it == p.values.end() ? nullptr : &it->second;
}
}  // namespace

double PhaseSpec::number(const std::string& key) const {
  const auto* v = find_value(*this, key);
  return v ? v->x : 0.0;
}
std::int64_t PhaseSpec::integer(const std::string& key) const {
  const auto* v = find_value(*this, key);
  return v ? v->i : 0;
}
bool PhaseSpec::flag(const std::string& key) const {
  const auto* v = find_value(*this, key);
  return v && v->b;
}
std::string PhaseSpec::text(const std::string& key) const {
  const auto* v = find_value(*this, key);
  return v ? v->s : std::string();
}
std::array<double, 3> PhaseSpec::triple(const std::string& key) const {
  const auto* v = find_value(*this, key);
  std::array<double, 3> t{0.0, 0.0, 0.0};
  if (v && v->list.size() == 3) std::copy(v->list.begin(), v->list.end(), t.begin());
  return t;
}
std::vector<double> PhaseSpec::list(const std::string& key) const {
  const auto* v = find_value(*this, key);
  return v ? v->list : std::vector<double>();
}

void PhaseChecks::exactly_one(const std::string& a, const std::string& b) {
  const bool has_a = given(a), has_b = given(b);
  if (has_a != has_b) return;
  report_phase(has_a ? b : "", "exactly one of '" + a + "' and '" + b + "' is required" + (has_a ? ", got both" : ""));
}

void PhaseChecks::at_most_one(const std::string& a, const std::string& b) {
  if (given(a) && given(b)) report(b, "'" + a + "' and '" + b + "' are exclusive");
}

}  // namespace pardem::io
