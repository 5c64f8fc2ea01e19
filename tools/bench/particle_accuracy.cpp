// Particle-level accuracy of the time integration (docs/accuracy.md, issue "Run time against
// error"): two-particle impacts driven through the whole engine (job text + CSV particle file ->
// io::load_job -> Simulation -> step), as tests/contact/test_two_particle.cpp does, at
// dt = tc/10 ... tc/200 for both integrators (time.integrator = "predictor" / "half-step").
//
// Measured, against the analytic values of ../shared/reference/physics.md sections 1 and 7:
//   - normal impact of the pairs (1, 1), (0.8, 0.8), (0.8, 1.2): the relative errors of the
//     contact duration tc = pi / sqrt(omega0^2 - eta^2) and of the restitution e_n = exp(-eta tc)
//     (and of the dissipation 1 - e_n, which is what the dashpot controls);
//   - oblique impact of two equal spheres (r = 1, v_n = 1e-3, mu = 0.1): the tangential
//     restitution beta(psi) for psi = 0.1 ... 20 against the table of physics.md 7; the largest
//     |beta - beta_table| over psi. The table itself is good to 1e-3 (two fine integrations),
//     so the error against the engine's own dt = tc/4000 result is reported as well.
// dt is always the pair's own tc divided by N (the bulk jobs use tc_min, of the (0.8, 0.8) pair:
// dt = tc_min/50 is tc(1,1)/70 for the mean pair).
// Where the contact starts inside a time step changes the discrete result; every case is run
// for K onset phases (the initial gap shifted by k/K of one step's approach, k = 0..K-1) and
// the mean (signed) and the largest absolute error over them are reported.
//
// Usage (one rank): particle_accuracy [--out FILE.md] [--phases K] [--scratch DIR]
//   default --out: <source>/tools/bench/results/particle-accuracy.md (+ .json beside it).
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#ifndef PARDEM_BINARY_DIR
#define PARDEM_BINARY_DIR "/tmp"
#endif
#ifndef PARDEM_SOURCE_DIR
#define PARDEM_SOURCE_DIR "."
#endif
#include "../../tests/support/scenes.hpp"

using namespace pardem;

namespace {

constexpr double kRho = 2000.0;
double mass(double a) { return kRho * 4.0 / 3.0 * M_PI * a * a * a; }
const contact::LawParams kLaw = contact::linear_law(1e5, 2e4, 100, 20, 0.1);  // the paper's law (physics.md 1)

std::string body(double dt, const std::string& integrator) {
  std::ostringstream s;
  s.precision(17);
  s << test::paper_law(kLaw.mu, kLaw.gamma_n, kLaw.gamma_t) << "[time]\ndt = " << dt << "\nintegrator = \""
    << integrator << "\"\n[neighbors]\nskin = 0.05\n"
    << "[safety]\nallow_unstable_dt = true\n"  // the 12-contact bound does not apply to 2 spheres
    << "[[phase]]\nname = \"run\"\nkind = \"relax\"\nduration = 100.0\n";
  return s.str();
}

struct Collision {
  bool ok = false;
  double tc = 0;
  Vec3 dv_before, dv_after, dw_after;
};

// As in tests/contact/test_two_particle.cpp: step until the pair has touched and separated; the
// contact duration from the linearly interpolated zero crossings of the overlap.
Collision collide(Simulation& sim, double a0, double a1) {
  Collision c;
  const Box box = sim.box();
  auto overlap = [&](const ParticleState& p0, const ParticleState& p1) {
    return a0 + a1 - box.separation(p0.pos, p1.pos).norm();
  };
  ParticleState p0 = test::state_of(sim, 0), p1 = test::state_of(sim, 1);
  c.dv_before = p0.v - p1.v;
  double prev = overlap(p0, p1), t_in = -1, t_prev = sim.time();
  for (int k = 0; k < 2000000; ++k) {
    sim.step(box.lengths(), false);
    p0 = test::state_of(sim, 0);
    p1 = test::state_of(sim, 1);
    const double now = overlap(p0, p1);
    const double t = sim.time();
    if (prev <= 0 && now > 0) t_in = t_prev + (t - t_prev) * (-prev) / (now - prev);
    if (t_in >= 0 && prev > 0 && now <= 0) {
      c.tc = t_prev + (t - t_prev) * prev / (prev - now) - t_in;
      c.dv_after = p0.v - p1.v;
      c.dw_after = a0 * p0.w + a1 * p1.w;
      c.ok = true;
      return c;
    }
    prev = now;
    t_prev = t;
  }
  return c;
}

struct Stats {  // of a signed error over the onset phases
  double mean = 0, maxabs = 0;
  int n = 0;
  void add(double e) {
    mean += e;
    maxabs = std::max(maxabs, std::fabs(e));
    ++n;
  }
  void finish() { mean = n ? mean / n : NAN; }
};

std::string g(double x, int prec = 2) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*e", prec, x);
  return b;
}

std::string scratch;
int counter = 0;

Simulation make_sim(const Comm& comm, double a0, double a1, const Vec3& d, const Vec3& v0, const Vec3& v1, double dt,
                    const std::string& integrator) {
  const std::string name = "acc" + std::to_string(counter++ % 4);
  return Simulation(comm,
                    test::particle_job(scratch, name, Vec3(20, 20, 20),
                                       test::pair_of(a0, a1, Vec3(10, 10, 10), d, v0, v1), body(dt, integrator)),
                    test::quiet_options());
}

struct NormalRow {
  std::string integrator;
  int N;
  double a0, a1;
  double tc_an, en_an;
  Stats tc, en, diss;
};

NormalRow normal_case(const Comm& comm, double a0, double a1, int N, const std::string& integ, int phases) {
  const double speed = 0.1;
  const auto timing = contact::normal_timing(kLaw, mass(a0), mass(a1));
  const double dt = timing.tc / N;
  NormalRow r{integ, N, a0, a1, timing.tc, timing.e_n, {}, {}, {}};
  for (int k = 0; k < phases; ++k) {
    const double gap = 0.01 + speed * dt * k / phases;
    Simulation sim =
        make_sim(comm, a0, a1, Vec3(a0 + a1 + gap, 0, 0), Vec3(-speed / 2, 0, 0), Vec3(speed / 2, 0, 0), dt, integ);
    const Collision c = collide(sim, a0, a1);
    if (!c.ok) throw std::runtime_error("normal impact: the particles never separated");
    const double en = -c.dv_after[0] / c.dv_before[0];
    r.tc.add(c.tc / timing.tc - 1.0);
    r.en.add(en / timing.e_n - 1.0);
    r.diss.add((1.0 - en) / (1.0 - timing.e_n) - 1.0);
  }
  r.tc.finish();
  r.en.finish();
  r.diss.finish();
  return r;
}

const double kPsi[] = {0.1, 1, 2, 3, 4, 5, 6, 8, 10, 20};
const double kBetaRef[] = {0.863, 0.837, 0.793, 0.724, 0.605, 0.395, 0.162, -0.128, -0.303, -0.651};
constexpr int kNpsi = 10;

// beta(psi) of two equal spheres r = 1 (physics.md 7), onset phase k of K.
double oblique_beta(const Comm& comm, double psi, double dt, const std::string& integ, int k, int K) {
  const double vn = 1e-3, vt = psi * kLaw.mu * vn;
  const double gap = 1e-5 + vn * dt * k / K;
  Simulation sim =
      make_sim(comm, 1, 1, Vec3(2.0 + gap, 0, 0), Vec3(-vn / 2, vt / 2, 0), Vec3(vn / 2, -vt / 2, 0), dt, integ);
  const Collision c = collide(sim, 1, 1);
  if (!c.ok) throw std::runtime_error("oblique impact: the particles never separated");
  const Vec3 vct = c.dv_after + Vec3(1, 0, 0).cross(c.dw_after);
  return -vct[1] / vt;
}

struct ObliqueRow {
  std::string integrator;
  int N;
  double beta[kNpsi];    // mean over the onset phases
  double max_table = 0;  // max over psi and phases of |beta - table|
  double max_fine = 0;   // ... of |beta - beta(dt = tc/4000, predictor)|
  int worst_psi = 0;
};

const int kNs[] = {10, 20, 50, 100, 200};
const char* const kIntegrators[] = {"predictor", "half-step"};
const double kPairs[][2] = {{1.0, 1.0}, {0.8, 0.8}, {0.8, 1.2}};

struct Sweep {
  int phases = 8, ophases = 4;  // onset phases: normal, oblique impacts
  std::vector<NormalRow> normal;
  double beta_fine[kNpsi];  // the engine's own converged beta (predictor, tc/4000, one phase)
  std::vector<ObliqueRow> oblique;
  double wall = 0;
};

// --out FILE.md, --phases K, --scratch DIR (into `scratch`); a usage error aborts with status 2.
std::string parse_options(int argc, char** argv, Sweep& sw) {
  std::string out = std::string(PARDEM_SOURCE_DIR) + "/tools/bench/results/particle-accuracy.md";
  scratch = "/tmp/particle-accuracy-" + std::to_string(getpid());
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc)
      out = argv[++i];
    else if (a == "--phases" && i + 1 < argc)
      sw.phases = std::max(1, std::atoi(argv[++i]));
    else if (a == "--scratch" && i + 1 < argc)
      scratch = argv[++i];
    else {
      std::fprintf(stderr, "usage: particle_accuracy [--out FILE.md] [--phases K] [--scratch DIR]\n");
      MPI_Abort(MPI_COMM_WORLD, 2);
    }
  }
  sw.ophases = std::max(1, sw.phases / 2);
  return out;
}

void run_normal(const Comm& comm, Sweep& sw) {
  for (const char* integ : kIntegrators)
    for (int N : kNs)
      for (const auto& p : kPairs) {
        sw.normal.push_back(normal_case(comm, p[0], p[1], N, integ, sw.phases));
        const auto& r = sw.normal.back();
        std::printf("normal %-9s tc/%-3d (%.1f,%.1f): tc %+.3e (max %.3e)  e_n %+.3e (max %.3e)\n", integ, N, p[0],
                    p[1], r.tc.mean, r.tc.maxabs, r.en.mean, r.en.maxabs);
        std::fflush(stdout);
      }
}

// Oblique impacts: the engine's own converged beta (predictor, tc/4000, one phase), then the sweep.
void run_oblique(const Comm& comm, Sweep& sw) {
  const double tc11 = contact::normal_timing(kLaw, mass(1), mass(1)).tc;
  for (int j = 0; j < kNpsi; ++j) sw.beta_fine[j] = oblique_beta(comm, kPsi[j], tc11 / 4000, "predictor", 0, 1);
  for (const char* integ : kIntegrators)
    for (int N : kNs) {
      ObliqueRow r{integ, N, {}, 0, 0, 0};
      for (int j = 0; j < kNpsi; ++j) {
        double sum = 0;
        for (int k = 0; k < sw.ophases; ++k) {
          const double b = oblique_beta(comm, kPsi[j], tc11 / N, integ, k, sw.ophases);
          sum += b;
          if (std::fabs(b - kBetaRef[j]) > r.max_table) {
            r.max_table = std::fabs(b - kBetaRef[j]);
            r.worst_psi = j;
          }
          r.max_fine = std::max(r.max_fine, std::fabs(b - sw.beta_fine[j]));
        }
        r.beta[j] = sum / sw.ophases;
      }
      sw.oblique.push_back(r);
      std::printf("oblique %-9s tc/%-3d: max |beta - table| %.3e (psi %g), max |beta - fine| %.3e\n", integ, N,
                  r.max_table, kPsi[r.worst_psi], r.max_fine);
      std::fflush(stdout);
    }
}

// The Markdown report: the header, the normal impacts and the summary table.
void markdown_normal(std::ostringstream& md, const Sweep& sw) {
  md << "# Particle-level accuracy of the time step (tools/bench/particle_accuracy.cpp)\n\n"
     << "Two-particle impacts through the whole engine (job file, CSV particle file, pair list, force "
        "kernel, integrator), paper's law: kn = 1e5, kt = 2e4, gamma_n = 100, gamma_t = 20, mu = 0.1, "
        "density 2000. dt = tc/N with tc the pair's own analytic contact duration. Each case is run for "
     << sw.phases << " (oblique: " << sw.ophases
     << ") onset phases of the contact inside a step; **mean** = mean signed relative error, **max** = "
        "largest absolute one over the phases. Normal impacts at relative speed 0.1. Wall time of the "
        "whole sweep: "
     << g(sw.wall, 1) << " s (1 rank).\n\n";
  md << "## Normal impact: relative error of tc and e_n (and of the dissipation 1 - e_n)\n\n"
     << "Analytic: tc = pi / sqrt(omega0^2 - eta^2), e_n = exp(-eta tc): ";
  for (const auto& p : kPairs) {
    const auto tm = contact::normal_timing(kLaw, mass(p[0]), mass(p[1]));
    md << "(" << p[0] << ", " << p[1] << "): tc = " << g(tm.tc, 5) << ", e_n = " << g(tm.e_n, 6) << "; ";
  }
  md << "\n\n| integrator | dt | pair | tc mean | tc max | e_n mean | e_n max | 1-e_n mean | 1-e_n max |\n"
     << "|---|---|---|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& r : sw.normal)
    md << "| " << r.integrator << " | tc/" << r.N << " | (" << r.a0 << ", " << r.a1 << ") | " << g(r.tc.mean) << " | "
       << g(r.tc.maxabs) << " | " << g(r.en.mean) << " | " << g(r.en.maxabs) << " | " << g(r.diss.mean) << " | "
       << g(r.diss.maxabs) << " |\n";
  md << "\nSummary: the largest |error| over the three pairs and the onset phases.\n\n"
     << "| integrator | dt | tc | e_n | 1 - e_n | beta: max over psi vs table | beta vs own tc/4000 |\n"
     << "|---|---|---:|---:|---:|---:|---:|\n";
  for (const char* integ : kIntegrators)
    for (int N : kNs) {
      double mt = 0, me = 0, md_ = 0;
      for (const auto& r : sw.normal)
        if (r.integrator == integ && r.N == N) {
          mt = std::max(mt, r.tc.maxabs);
          me = std::max(me, r.en.maxabs);
          md_ = std::max(md_, r.diss.maxabs);
        }
      const auto& o = *std::find_if(sw.oblique.begin(), sw.oblique.end(),
                                    [&](const ObliqueRow& x) { return x.integrator == integ && x.N == N; });
      md << "| " << integ << " | tc/" << N << " | " << g(mt) << " | " << g(me) << " | " << g(md_) << " | "
         << g(o.max_table) << " (psi " << kPsi[o.worst_psi] << ") | " << g(o.max_fine) << " |\n";
    }
}

// The Markdown report's oblique impacts: beta(psi) per integrator and dt.
void markdown_oblique(std::ostringstream& md, const Sweep& sw) {
  md << "\n## Oblique impact: beta(psi), two spheres r = 1, v_n = 1e-3 (mean over the onset phases)\n\n"
     << "| integrator | dt |";
  for (double p : kPsi) md << " psi " << p << " |";
  md << " max abs vs table | max abs vs tc/4000 |\n|---|---|";
  for (int j = 0; j < kNpsi + 2; ++j) md << "---:|";
  md << "\n| table (physics.md 7) | tc/4000 |";
  for (double b : kBetaRef) md << " " << b << " |";
  md << " | |\n| predictor (this code) | tc/4000 |";
  char buf[64];
  for (double b : sw.beta_fine) {
    std::snprintf(buf, sizeof buf, " %.4f |", b);
    md << buf;
  }
  md << " | |\n";
  for (const auto& r : sw.oblique) {
    md << "| " << r.integrator << " | tc/" << r.N << " |";
    for (double b : r.beta) {
      std::snprintf(buf, sizeof buf, " %.4f |", b);
      md << buf;
    }
    md << " " << g(r.max_table) << " | " << g(r.max_fine) << " |\n";
  }
  md << "\nThe table is given to 3 decimals and its two integrations agree to 1e-3: errors against it "
        "below about 1e-3 are not resolved; the last column compares with this code's own "
        "dt = tc/4000 predictor result.\n";
}

void json_list(std::ostringstream& j, const double* x, int n) {
  for (int k = 0; k < n; ++k) j << x[k] << (k + 1 < n ? ", " : "");
}

std::string json(const Sweep& sw) {
  std::ostringstream j;
  j.precision(10);
  j << "{\n \"phases\": " << sw.phases << ", \"oblique_phases\": " << sw.ophases << ", \"wall_s\": " << sw.wall
    << ",\n \"normal\": [\n";
  for (size_t i = 0; i < sw.normal.size(); ++i) {
    const auto& r = sw.normal[i];
    j << "  {\"integrator\": \"" << r.integrator << "\", \"dt_over_tc\": " << 1.0 / r.N << ", \"N\": " << r.N
      << ", \"pair\": [" << r.a0 << ", " << r.a1 << "], \"tc\": " << r.tc_an << ", \"e_n\": " << r.en_an
      << ", \"tc_err_mean\": " << r.tc.mean << ", \"tc_err_max\": " << r.tc.maxabs
      << ", \"en_err_mean\": " << r.en.mean << ", \"en_err_max\": " << r.en.maxabs
      << ", \"diss_err_mean\": " << r.diss.mean << ", \"diss_err_max\": " << r.diss.maxabs << "}"
      << (i + 1 < sw.normal.size() ? "," : "") << "\n";
  }
  j << " ],\n \"psi\": [";
  json_list(j, kPsi, kNpsi);
  j << "],\n \"beta_table\": [";
  json_list(j, kBetaRef, kNpsi);
  j << "],\n \"beta_fine\": [";
  json_list(j, sw.beta_fine, kNpsi);
  j << "],\n \"oblique\": [\n";
  for (size_t i = 0; i < sw.oblique.size(); ++i) {
    const auto& r = sw.oblique[i];
    j << "  {\"integrator\": \"" << r.integrator << "\", \"N\": " << r.N << ", \"beta\": [";
    json_list(j, r.beta, kNpsi);
    j << "], \"max_err_table\": " << r.max_table << ", \"max_err_fine\": " << r.max_fine << "}"
      << (i + 1 < sw.oblique.size() ? "," : "") << "\n";
  }
  j << " ]\n}\n";
  return j.str();
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int status = 0;
  try {
    Sweep sw;
    const std::string out = parse_options(argc, argv, sw);
    Comm comm;
    if (comm.size() != 1) throw std::runtime_error("run particle_accuracy on one rank");
    if (std::system(("mkdir -p " + scratch).c_str()) != 0) throw std::runtime_error("cannot create " + scratch);
    const double t0 = MPI_Wtime();
    run_normal(comm, sw);
    run_oblique(comm, sw);
    sw.wall = MPI_Wtime() - t0;
    std::ostringstream md;
    markdown_normal(md, sw);
    markdown_oblique(md, sw);
    std::ofstream(out) << md.str();
    std::string js = out.size() > 3 && out.substr(out.size() - 3) == ".md" ? out.substr(0, out.size() - 3) : out;
    js += ".json";
    std::ofstream(js) << json(sw);
    std::printf("\n%s\nwritten: %s, %s\n", md.str().c_str(), out.c_str(), js.c_str());
    std::system(("rm -rf " + scratch).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "particle_accuracy: error: %s\n", e.what());
    status = 1;
  }
  MPI_Finalize();
  return status;
}
