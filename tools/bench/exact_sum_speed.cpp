// Nanoseconds per ExactAccumulator::add on the minimiser's workload: dot products of two vectors
// of 3N = 27783 entries with random signs and a spread of magnitudes (the displacement-like and
// force-like vectors of an N = 9261 minimisation). Prints the minimum over repeats of one dot,
// the same dot in plain double arithmetic for scale, and writes both to the file given.
// cmake --build build --target exact_sum_speed && build/bin/exact_sum_speed [OUT.txt]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "pardem/core/exact_sum.hpp"
#include "pardem/core/random.hpp"

using namespace pardem;

int main(int argc, char** argv) {
  const std::size_t n = 27783;
  const int repeats = 400;
  Random rng(3);
  std::vector<double> a(n), b(n);
  for (std::size_t i = 0; i < n; ++i) {
    a[i] = (rng.uniform() - 0.5) * std::pow(10.0, 6 * rng.uniform());
    b[i] = (rng.uniform() - 0.5) * std::pow(10.0, -6 * rng.uniform());
  }
  double best_exact = 1e30, best_plain = 1e30, exact = 0, plain = 0;
  for (int r = 0; r < repeats; ++r) {
    auto t0 = std::chrono::steady_clock::now();
    ExactAccumulator acc;
    for (std::size_t i = 0; i < n; ++i) acc.add(a[i] * b[i]);
    exact = acc.value();
    auto t1 = std::chrono::steady_clock::now();
    double s = 0;
    for (std::size_t i = 0; i < n; ++i) s += a[i] * b[i];
    plain = s;
    auto t2 = std::chrono::steady_clock::now();
    best_exact = std::min(best_exact, std::chrono::duration<double>(t1 - t0).count());
    best_plain = std::min(best_plain, std::chrono::duration<double>(t2 - t1).count());
  }
  char line[256];
  std::snprintf(line, sizeof line,
                "exact dot of %zu: %.1f us (%.2f ns per add); plain double dot: %.1f us (%.2f ns); "
                "values %.17g / %.17g\n",
                n, best_exact * 1e6, best_exact * 1e9 / n, best_plain * 1e6, best_plain * 1e9 / n, exact, plain);
  std::fputs(line, stdout);
  if (argc > 1) {
    if (std::FILE* f = std::fopen(argv[1], "w")) {
      std::fputs(line, f);
      std::fclose(f);
    }
  }
  return 0;
}
