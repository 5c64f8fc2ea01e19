// A line search on the slope alone, registered with TAO as "pardem-slope". TAO's own line
// searches (More-Thuente, Armijo) compare energies; near a minimum the energy changes by
// |g|^2 / lambda, which falls below the rounding noise of the energy (a sum over all contacts)
// long before max|F| / <f_n> reaches 1e-10: they stall there. The slope phi'(a) = g(x + a s) . s
// is an exact sum of forces, accurate to the end. This search brackets the first zero of phi'
// (where phi' turns from negative to positive: a minimum along the line), by doubling then
// safeguarded secant steps, and accepts |phi'(a)| <= sigma |phi'(0)| (the strong Wolfe
// curvature condition; with phi' < 0 up to a, phi decreased on the way).
#include <petsc/private/taolinesearchimpl.h>

#include <cmath>

#include "pardem/minimize/petsc_session.hpp"
#include "tao_solver.hpp"

namespace pardem::minimize {

namespace {

constexpr double kSigma = 0.1;  // curvature tolerance (CG needs a fairly exact search)
constexpr int kMaxEvaluations = 40;

struct SlopeData {
  Vec start = nullptr;
};

PetscErrorCode slope_destroy(TaoLineSearch ls) {
  auto* d = static_cast<SlopeData*>(ls->data);
  if (d) VecDestroy(&d->start);
  delete d;
  ls->data = nullptr;
  return 0;
}

PetscErrorCode slope_apply(TaoLineSearch ls, Vec x, PetscReal* f, Vec g, Vec s) {
  auto* d = static_cast<SlopeData*>(ls->data);
  return guarded([&] {
    if (!d->start) check(VecDuplicate(x, &d->start), "VecDuplicate");
    check(VecCopy(x, d->start), "VecCopy");
    PetscReal slope0 = 0;
    check(VecDot(g, s, &slope0), "VecDot");
    ls->reason = TAOLINESEARCH_CONTINUE_ITERATING;
    if (!(slope0 < 0)) {  // not a descent direction: the solver resets its direction
      ls->step = 0;
      ls->reason = TAOLINESEARCH_FAILED_ASCENT;
      return;
    }
    double lo = 0, slope_lo = slope0, hi = -1, slope_hi = 0;
    double a = ls->initstep > 0 ? ls->initstep : 1.0;
    const double f0 = *f;
    for (int k = 0; k < kMaxEvaluations; ++k) {
      check(VecWAXPY(x, a, s, d->start), "VecWAXPY");
      check(TaoLineSearchComputeObjectiveAndGradient(ls, x, f, g), "line search evaluation");
      PetscReal slope = 0;
      check(VecDot(g, s, &slope), "VecDot");
      if (!std::isfinite(*f) || !std::isfinite(slope)) {
        hi = a;  // too far: treat as beyond the minimum
        slope_hi = std::fabs(slope0);
      } else if (std::fabs(slope) <= kSigma * std::fabs(slope0) && *f <= f0 + 1e-12 * std::fabs(f0)) {
        ls->step = a;
        ls->reason = TAOLINESEARCH_SUCCESS;
        return;
      } else if (slope < 0) {
        lo = a;
        slope_lo = slope;
      } else {
        hi = a;
        slope_hi = slope;
      }
      if (hi < 0) {
        a *= 2;
        continue;
      }
      // Secant on the slope between lo and hi, kept off the ends of the bracket.
      const double secant = lo - slope_lo * (hi - lo) / (slope_hi - slope_lo);
      a = std::fmin(std::fmax(secant, lo + 0.1 * (hi - lo)), hi - 0.1 * (hi - lo));
    }
    // No acceptable step: return the best bracket end (lo moved downhill) or fail.
    ls->step = lo;
    check(VecWAXPY(x, lo, s, d->start), "VecWAXPY");
    check(TaoLineSearchComputeObjectiveAndGradient(ls, x, f, g), "line search evaluation");
    ls->reason = lo > 0 ? TAOLINESEARCH_HALTED_MAXFCN : TAOLINESEARCH_FAILED_BADPARAMETER;
  });
}

PetscErrorCode slope_create(TaoLineSearch ls) {
  ls->data = new SlopeData;
  ls->initstep = 1.0;
  ls->ops->apply = slope_apply;
  ls->ops->destroy = slope_destroy;
  return 0;
}

}  // namespace

const char* slope_line_search() {
  static bool registered = false;
  if (!registered) {
    check(TaoLineSearchRegister("pardem-slope", slope_create), "TaoLineSearchRegister");
    registered = true;
  }
  return "pardem-slope";
}

}  // namespace pardem::minimize
