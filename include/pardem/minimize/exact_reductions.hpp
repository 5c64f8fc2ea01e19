#pragma once
// Exact, order-independent reductions over distributed arrays, and their installation on PETSc
// vectors. PETSc's own VecDot/VecNorm end in a floating-point MPI_Allreduce whose rounding depends
// on the rank count; with these, every reduction a minimiser sees is the correctly rounded value
// of the exact sum of the (rounded) products, whatever the partition. FIRE uses the same functions.
#include <petscvec.h>

#include <array>
#include <cstddef>

#include "pardem/parallel/comm.hpp"

namespace pardem::minimize {

// sum_i a_i b_i over all ranks (each product rounded once, then summed exactly).
double exact_dot(const Comm& comm, const double* a, const double* b, std::size_t n);
// sum_i |a_i| and sum_i a_i^2 over all ranks, exactly.
double exact_sum_abs(const Comm& comm, const double* a, std::size_t n);
double exact_sum_squares(const Comm& comm, const double* a, std::size_t n);
// max_i |a_i| over all ranks (a max is exact in any order).
double max_abs(const Comm& comm, const double* a, std::size_t n);

// The PETSc vector operations replaced by exact ones (each call is counted, for tests and docs).
enum class ExactOp {
  Dot,
  TDot,
  MDot,
  MTDot,
  Norm,
  DotLocal,
  TDotLocal,
  NormLocal,
  MDotLocal,
  MTDotLocal,
  Sum,
  DotNorm2,
  Count
};
const char* exact_op_name(ExactOp op);
using ExactOpCounts = std::array<long, static_cast<std::size_t>(ExactOp::Count)>;
ExactOpCounts exact_op_counts();
void reset_exact_op_counts();

// Replaces every reduction of v (and of all vectors later duplicated from it) by the exact ones.
// The *_local operations, used by PETSc's split reductions (VecDotBegin/End), compute the exact
// global value themselves and return it on rank 0 and +0 elsewhere, so that the split reduction's
// floating-point sum over ranks (x + 0 + ... + 0) is exact too.
void install_exact_reductions(Vec v);

}  // namespace pardem::minimize
