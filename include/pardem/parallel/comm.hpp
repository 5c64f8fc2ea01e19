#pragma once
// A thin MPI wrapper: the communicator the engine runs on and the reductions it needs.
// Reductions of doubles that feed output go through ExactAccumulator so that results do not
// depend on the rank count; max/min are exact by nature.
#include <mpi.h>

#include <cstdint>
#include <vector>

#include "pardem/core/exact_sum.hpp"

namespace pardem {

class Comm {
 public:
  explicit Comm(MPI_Comm c = MPI_COMM_WORLD);
  MPI_Comm raw() const { return comm_; }
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }

  double max(double x) const;
  double min(double x) const;
  std::int64_t sum(std::int64_t x) const;
  std::int64_t max(std::int64_t x) const;
  void max_inplace(std::vector<double>& xs) const;       // element-wise
  void sum_inplace(std::vector<std::int64_t>& xs) const;  // element-wise
  // Element-wise exact sum of accumulators over all ranks (every rank gets the result).
  void sum_inplace(std::vector<ExactAccumulator>& acc) const;
  bool any(bool flag) const;
  void barrier() const;
  // Gathers variable-length byte blocks to root (rank order); returns the concatenation on root.
  std::vector<char> gather_bytes(const std::vector<char>& mine) const;
  // All-to-all of variable-length byte blocks: send[r] goes to rank r; returns what each rank sent
  // here, concatenated in rank order.
  std::vector<char> alltoall_bytes(const std::vector<std::vector<char>>& send) const;
  // Exclusive prefix sum over ranks (0 on rank 0).
  std::int64_t exscan(std::int64_t x) const;

 private:
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
};

}  // namespace pardem
