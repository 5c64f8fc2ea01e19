#include "pardem/minimize/exact_reductions.hpp"

#include <petsc/private/vecimpl.h>  // struct _VecOps: the slot numbers of VecSetOperation

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "pardem/core/error.hpp"
#include "pardem/minimize/petsc_session.hpp"

namespace pardem::minimize {

namespace {

ExactOpCounts g_counts{};

void count(ExactOp op) { ++g_counts[static_cast<std::size_t>(op)]; }

// A non-finite entry makes the sum NaN (as a floating-point sum would; the solvers test for it).
double value_of(const ExactAccumulator& acc) {
  return acc.overflow() ? std::numeric_limits<double>::quiet_NaN() : acc.value();
}

double reduce(const Comm& comm, ExactAccumulator acc) {
  std::vector<ExactAccumulator> v{acc};
  comm.sum_inplace(v);
  return value_of(v[0]);
}

Comm comm_of(Vec v) {
  MPI_Comm c;
  PetscObjectGetComm(reinterpret_cast<PetscObject>(v), &c);
  return Comm(c);
}

// Local arrays of a vector, read-only, restored on scope exit.
class ReadArray {
 public:
  explicit ReadArray(Vec v) : v_(v) {
    VecGetArrayRead(v_, &a_);
    VecGetLocalSize(v_, &n_);
  }
  ~ReadArray() { VecRestoreArrayRead(v_, &a_); }
  const double* data() const { return a_; }
  std::size_t size() const { return static_cast<std::size_t>(n_); }

 private:
  Vec v_;
  const PetscScalar* a_ = nullptr;
  PetscInt n_ = 0;
};

double dot_of(Vec x, Vec y) {
  ReadArray a(x), b(y);
  return exact_dot(comm_of(x), a.data(), b.data(), a.size());
}

PetscErrorCode exact_vec_dot(Vec x, Vec y, PetscScalar* z) {
  return guarded([&] {
    count(ExactOp::Dot);
    *z = dot_of(x, y);
  });
}

PetscErrorCode exact_vec_tdot(Vec x, Vec y, PetscScalar* z) {
  return guarded([&] {
    count(ExactOp::TDot);
    *z = dot_of(x, y);
  });
}

void mdot_of(Vec x, PetscInt n, const Vec y[], PetscScalar* z) {
  ReadArray a(x);
  std::vector<ExactAccumulator> acc(static_cast<std::size_t>(n));
  for (PetscInt j = 0; j < n; ++j) {
    ReadArray b(y[j]);
    for (std::size_t i = 0; i < a.size(); ++i) acc[j].add(a.data()[i] * b.data()[i]);
  }
  comm_of(x).sum_inplace(acc);
  for (PetscInt j = 0; j < n; ++j) z[j] = value_of(acc[j]);
}

PetscErrorCode exact_vec_mdot(Vec x, PetscInt n, const Vec y[], PetscScalar* z) {
  return guarded([&] {
    count(ExactOp::MDot);
    mdot_of(x, n, y, z);
  });
}

PetscErrorCode exact_vec_mtdot(Vec x, PetscInt n, const Vec y[], PetscScalar* z) {
  return guarded([&] {
    count(ExactOp::MTDot);
    mdot_of(x, n, y, z);
  });
}

// NORM_1_AND_2 writes two numbers (z[0] = 1-norm, z[1] = 2-norm).
void norm_of(Vec x, NormType type, PetscReal* z) {
  ReadArray a(x);
  const Comm comm = comm_of(x);
  switch (type) {
    case NORM_1:
      z[0] = exact_sum_abs(comm, a.data(), a.size());
      break;
    case NORM_2:
    case NORM_FROBENIUS:
      z[0] = std::sqrt(exact_sum_squares(comm, a.data(), a.size()));
      break;
    case NORM_INFINITY:
      z[0] = max_abs(comm, a.data(), a.size());
      break;
    case NORM_1_AND_2:
      z[0] = exact_sum_abs(comm, a.data(), a.size());
      z[1] = std::sqrt(exact_sum_squares(comm, a.data(), a.size()));
      break;
  }
}

PetscErrorCode exact_vec_norm(Vec x, NormType type, PetscReal* z) {
  return guarded([&] {
    count(ExactOp::Norm);
    norm_of(x, type, z);
  });
}

// Split reductions sum the local values over ranks in floating point afterwards: hand them the
// exact global value on rank 0 and zeros elsewhere (a max-type norm is the same on every rank).
bool keeps_local(Vec x) { return comm_of(x).rank() == 0; }

PetscErrorCode exact_vec_dot_local(Vec x, Vec y, PetscScalar* z) {
  return guarded([&] {
    count(ExactOp::DotLocal);
    const double d = dot_of(x, y);
    *z = keeps_local(x) ? d : 0.0;
  });
}

PetscErrorCode exact_vec_tdot_local(Vec x, Vec y, PetscScalar* z) {
  return guarded([&] {
    count(ExactOp::TDotLocal);
    const double d = dot_of(x, y);
    *z = keeps_local(x) ? d : 0.0;
  });
}

PetscErrorCode exact_vec_norm_local(Vec x, NormType type, PetscReal* z) {
  return guarded([&] {
    count(ExactOp::NormLocal);
    norm_of(x, type, z);
    if (type != NORM_INFINITY && !keeps_local(x)) {
      z[0] = 0.0;
      if (type == NORM_1_AND_2) z[1] = 0.0;
    }
  });
}

PetscErrorCode exact_vec_mdot_local(Vec x, PetscInt n, const Vec y[], PetscScalar* z) {
  return guarded([&] {
    count(ExactOp::MDotLocal);
    mdot_of(x, n, y, z);
    if (!keeps_local(x)) std::fill(z, z + n, 0.0);
  });
}

PetscErrorCode exact_vec_mtdot_local(Vec x, PetscInt n, const Vec y[], PetscScalar* z) {
  return guarded([&] {
    count(ExactOp::MTDotLocal);
    mdot_of(x, n, y, z);
    if (!keeps_local(x)) std::fill(z, z + n, 0.0);
  });
}

PetscErrorCode exact_vec_sum(Vec x, PetscScalar* z) {
  return guarded([&] {
    count(ExactOp::Sum);
    ReadArray a(x);
    ExactAccumulator acc;
    for (std::size_t i = 0; i < a.size(); ++i) acc.add(a.data()[i]);
    *z = reduce(comm_of(x), acc);
  });
}

PetscErrorCode exact_vec_dotnorm2(Vec s, Vec t, PetscScalar* dp, PetscScalar* nm) {
  return guarded([&] {
    count(ExactOp::DotNorm2);
    ReadArray a(s), b(t);
    std::vector<ExactAccumulator> acc(2);
    for (std::size_t i = 0; i < a.size(); ++i) {
      acc[0].add(a.data()[i] * b.data()[i]);
      acc[1].add(b.data()[i] * b.data()[i]);
    }
    comm_of(s).sum_inplace(acc);
    *dp = value_of(acc[0]);
    *nm = value_of(acc[1]);
  });
}

// Vectors the solvers duplicate (work vectors, LMVM history) get the same operations.
PetscErrorCode (*g_type_duplicate)(Vec, Vec*) = nullptr;

PetscErrorCode exact_vec_duplicate(Vec x, Vec* y) {
  PetscErrorCode ierr = g_type_duplicate(x, y);
  if (ierr) return ierr;
  install_exact_reductions(*y);
  return 0;
}

template <class F>
void set_op(Vec v, std::size_t offset, F* f) {
  const auto slot = static_cast<VecOperation>(offset / sizeof(void (*)(void)));
  if (VecSetOperation(v, slot, reinterpret_cast<void (*)(void)>(f))) throw Error("PETSc: VecSetOperation failed");
}

}  // namespace

double exact_dot(const Comm& comm, const double* a, const double* b, std::size_t n) {
  ExactAccumulator acc;
  for (std::size_t i = 0; i < n; ++i) acc.add(a[i] * b[i]);
  return reduce(comm, acc);
}

double exact_sum_abs(const Comm& comm, const double* a, std::size_t n) {
  ExactAccumulator acc;
  for (std::size_t i = 0; i < n; ++i) acc.add(std::fabs(a[i]));
  return reduce(comm, acc);
}

double exact_sum_squares(const Comm& comm, const double* a, std::size_t n) { return exact_dot(comm, a, a, n); }

double max_abs(const Comm& comm, const double* a, std::size_t n) {
  double m = 0.0;
  for (std::size_t i = 0; i < n; ++i) m = std::max(m, std::fabs(a[i]));
  return comm.max(m);
}

const char* exact_op_name(ExactOp op) {
  static const char* names[] = {"VecDot",       "VecTDot",       "VecMDot",      "VecMTDot",
                                "VecNorm",      "VecDotBegin",   "VecTDotBegin", "VecNormBegin",
                                "VecMDotBegin", "VecMTDotBegin", "VecSum",       "VecDotNorm2"};
  return names[static_cast<std::size_t>(op)];
}

ExactOpCounts exact_op_counts() { return g_counts; }
void reset_exact_op_counts() { g_counts.fill(0); }

void install_exact_reductions(Vec v) {
  if (v->ops->duplicate != exact_vec_duplicate) {
    if (g_type_duplicate && g_type_duplicate != v->ops->duplicate)
      throw Error("exact reductions: vectors of two different PETSc types");
    g_type_duplicate = v->ops->duplicate;
  }
  set_op(v, offsetof(_VecOps, duplicate), exact_vec_duplicate);
  set_op(v, offsetof(_VecOps, dot), exact_vec_dot);
  set_op(v, offsetof(_VecOps, tdot), exact_vec_tdot);
  set_op(v, offsetof(_VecOps, mdot), exact_vec_mdot);
  set_op(v, offsetof(_VecOps, mtdot), exact_vec_mtdot);
  set_op(v, offsetof(_VecOps, norm), exact_vec_norm);
  set_op(v, offsetof(_VecOps, dot_local), exact_vec_dot_local);
  set_op(v, offsetof(_VecOps, tdot_local), exact_vec_tdot_local);
  set_op(v, offsetof(_VecOps, norm_local), exact_vec_norm_local);
  set_op(v, offsetof(_VecOps, mdot_local), exact_vec_mdot_local);
  set_op(v, offsetof(_VecOps, mtdot_local), exact_vec_mtdot_local);
  set_op(v, offsetof(_VecOps, sum), exact_vec_sum);
  set_op(v, offsetof(_VecOps, dotnorm2), exact_vec_dotnorm2);
}

}  // namespace pardem::minimize
