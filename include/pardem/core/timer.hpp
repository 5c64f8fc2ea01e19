#pragma once
// Named wall-clock timers for the end-of-run breakdown (pair, neighbors, halo, analysis, I/O).
#include <array>
#include <chrono>

namespace pardem {

enum class Section { Pair, Neighbors, Halo, Integrate, Analysis, IO, Other, Count };
const char* section_name(Section s);

class Timers {
 public:
  void add(Section s, double seconds) { t_[static_cast<int>(s)] += seconds; }
  double get(Section s) const { return t_[static_cast<int>(s)]; }
  void clear() { t_.fill(0.0); }

 private:
  std::array<double, static_cast<int>(Section::Count)> t_{};
};

inline double wall_seconds() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}

// Adds the lifetime of the scope to one section.
class ScopedTimer {
 public:
  ScopedTimer(Timers& t, Section s) : t_(t), s_(s), start_(wall_seconds()) {}
  ~ScopedTimer() { t_.add(s_, wall_seconds() - start_); }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  Timers& t_;
  Section s_;
  double start_;
};

}  // namespace pardem
