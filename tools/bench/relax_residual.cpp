// Damped dynamics (what a relax phase does) from a packing scaled affinely to a volume fraction:
// max_i |F_i| / <f_n> against steps and wall time, for tools/bench/minimize_table.py.
// usage: relax_residual JOB.toml VOLUME_FRACTION MAX_STEPS EVERY [key=value ...]
//   JOB.toml (e.g. jobs/jamming/step.toml) gives the law, the damping and particles.start_from;
//   key=value are --set overrides. Prints "step,wall_seconds,residual" lines until the residual
//   is below 1e-10 or MAX_STEPS.
#include <mpi.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "pardem/run/phase_kind.hpp"
#include "pardem/core/timer.hpp"
#include "pardem/io/job.hpp"
#include "pardem/run/simulation.hpp"

using namespace pardem;

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  if (argc < 5) {
    std::fprintf(stderr, "usage: relax_residual JOB.toml VOLUME_FRACTION MAX_STEPS EVERY [key=value ...]\n");
    MPI_Finalize();
    return 2;
  }
  {
    Comm comm(MPI_COMM_WORLD);
    std::vector<std::string> sets(argv + 5, argv + argc);
    RunOptions o;
    o.quiet = true;
    o.write_files = false;
    Simulation sim(comm, pardem::load_job(argv[1], sets), o);
    const double target = std::atof(argv[2]);
    const long max_steps = std::atol(argv[3]), every = std::atol(argv[4]);
    Engine& e = sim.engine();
    e.evaluate_forces(true);
    const double now = sim.measure().volume_fraction;
    const Vec3 L = e.box().lengths() * std::cbrt(now / target);
    e.set_box(L);  // affine: the fractional positions stay
    e.refresh();
    auto residual = [&] {
      e.evaluate_forces(true);
      const GlobalQuantities g = sim.measure();
      double m = 0;
      for (double f : e.owned_forces()) m = std::max(m, std::fabs(f));
      return comm.max(m) / g.mean_fn;
    };
    const double t0 = wall_seconds();
    double r = residual();
    if (comm.root()) std::printf("0,0,%.6g\n", r);
    for (long k = 1; k <= max_steps && !(r < 1e-10); ++k) {
      const bool rec = k % every == 0;
      sim.step(L, rec);
      if (!rec) continue;
      const GlobalQuantities g = sim.measure();
      double m = 0;
      for (double f : e.owned_forces()) m = std::max(m, std::fabs(f));
      r = comm.max(m) / g.mean_fn;
      if (comm.root()) std::printf("%ld,%.4f,%.6g\n", k, wall_seconds() - t0, r);
      std::fflush(stdout);
    }
  }
  MPI_Finalize();
  return 0;
}
