// Speed of the vectorised contact law alone (contact/batch.hpp), without the pair loop's gather
// and scatter: ns per touching contact over full batches of realistic inputs (docs/performance.md,
// "Profiling on the Intel machine"). Separates the cost of the law from the rest of the pair
// loop; `-mprefer-vector-width=512` and other flags can be compared by building it twice.
//
// Usage: law_speed [--out FILE.md] [--reps R]   (default out: tools/bench/results/law-speed.md)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <string>

#include "pardem/contact/batch.hpp"
#include "pardem/contact/linear_spring_dashpot.hpp"

using namespace pardem::contact;

namespace {

// One batch of touching pairs of radius 1 with overlaps up to 1 % and small relative velocities
// (the paper's scene: kn = 1e5, kt = 2e4, gamma 100 / 20, mu = 0.1, dt = tc_min / 50).
void fill(BatchIn& in) {
  std::mt19937_64 g(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int l = 0; l < kBatch; ++l) {
    const double d[3] = {1.99 + 0.01 * u(g), 0.1 * u(g), 0.1 * u(g)};
    for (int a = 0; a < 3; ++a) {
      in.d[a][l] = d[a];
      in.dvp[a][l] = 0.01 * u(g);
      in.dvh[a][l] = 0.01 * u(g);
      in.wpi[a][l] = 0.01 * u(g);
      in.wpj[a][l] = 0.01 * u(g);
      in.whi[a][l] = 0.01 * u(g);
      in.whj[a][l] = 0.01 * u(g);
      in.xi[a][l] = 1e-3 * u(g);
    }
    in.r2[l] = (d[0] * d[0] + d[1] * d[1]) + d[2] * d[2];
    in.ai[l] = in.aj[l] = 1.0;
  }
}

template <bool Friction, bool Damping>
double ns_per_contact(const BatchIn& start, int reps) {
  LawParams p;
  p.kn = 1e5;
  p.kt = 2e4;
  p.gamma_n = 100;
  p.gamma_t = 20;
  p.mu = 0.1;
  const LinearSpringDashpot<Friction, Damping> law(p, 0.0092);
  static BatchIn in;
  static BatchOut out;
  double best = 1e300;
  for (int trial = 0; trial < 5; ++trial) {  // best of 5: the machine is shared
    in = start;
    double sink = 0.0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int r = 0; r < reps; ++r) {
      std::memcpy(static_cast<void*>(in.xi), start.xi, sizeof in.xi);  // the law updates springs in place
      run_batch(law, kBatch, in, out);
      sink += out.f[0][r % kBatch];
    }
    const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
    volatile double keep = sink;  // the results are used: the loop cannot be optimised away
    (void)keep;
    best = std::min(best, ns / (static_cast<double>(reps) * kBatch));
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out_path = std::string(PARDEM_SOURCE_DIR) + "/tools/bench/results/law-speed.md";
  int reps = 100000;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--out" && k + 1 < argc)
      out_path = argv[++k];
    else if (a == "--reps" && k + 1 < argc)
      reps = std::stoi(argv[++k]);
    else {
      std::fprintf(stderr, "usage: law_speed [--out FILE.md] [--reps R]\n");
      return 2;
    }
  }
  static BatchIn start;
  fill(start);
  const double general = ns_per_contact<true, true>(start, reps);
  const double undamped = ns_per_contact<true, false>(start, reps);
  const double frictionless = ns_per_contact<false, true>(start, reps);
  char text[1024];
  std::snprintf(text, sizeof text,
                "# Contact law speed (tools/bench/law_speed.cpp)\n\n"
                "ns per touching contact, best of 5 x %d batches of %d, the law alone (no gather or scatter; "
                "the spring copy of 24 bytes per contact included).\n\n"
                "| variant | ns per contact |\n|---|---:|\n"
                "| friction + damping (general) | %.2f |\n| friction, no damping | %.2f |\n"
                "| frictionless, damping | %.2f |\n",
                reps, kBatch, general, undamped, frictionless);
  std::fputs(text, stdout);
  std::ofstream(out_path) << text;
  std::printf("written: %s\n", out_path.c_str());
  return 0;
}
