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
  void max_inplace(std::vector<double>& xs) const;        // element-wise
  void sum_inplace(std::vector<std::int64_t>& xs) const;  // element-wise
  // Element-wise exact sum of accumulators over all ranks (every rank gets the result).
  void sum_inplace(std::vector<ExactAccumulator>& acc) const;
  bool any(bool flag) const;
  void barrier() const;
  // Gathers variable-length byte blocks to root (rank order); returns the concatenation on root.
  std::vector<char> gather_bytes(const std::vector<char>& mine) const;
  // All-to-all of variable-length byte blocks, in two calls: alltoall_counts tells every rank how
  // many bytes each rank will send it; alltoallv_bytes then sends send_bytes[r] bytes (the blocks
  // one after another in `send`, rank order) to rank r and receives recv_bytes[r] from rank r
  // into `recv`, in rank order. A block over 2 GiB is refused (MPI counts are int).
  std::vector<std::int64_t> alltoall_counts(const std::vector<std::int64_t>& send_bytes) const;
  void alltoallv_bytes(const void* send, const std::vector<std::int64_t>& send_bytes, void* recv,
                       const std::vector<std::int64_t>& recv_bytes) const;
  // Exclusive prefix sum over ranks (0 on rank 0).
  std::int64_t exscan(std::int64_t x) const;

 private:
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
};

}  // namespace pardem
