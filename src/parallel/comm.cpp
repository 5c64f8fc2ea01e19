#include "pardem/parallel/comm.hpp"

#include <limits>
#include <stdexcept>

namespace pardem {

Comm::Comm(MPI_Comm c) : comm_(c) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
}

double Comm::max(double x) const {
  double r = x;
  MPI_Allreduce(&x, &r, 1, MPI_DOUBLE, MPI_MAX, comm_);
  return r;
}

double Comm::min(double x) const {
  double r = x;
  MPI_Allreduce(&x, &r, 1, MPI_DOUBLE, MPI_MIN, comm_);
  return r;
}

std::int64_t Comm::sum(std::int64_t x) const {
  std::int64_t r = x;
  MPI_Allreduce(&x, &r, 1, MPI_INT64_T, MPI_SUM, comm_);
  return r;
}

std::int64_t Comm::max(std::int64_t x) const {
  std::int64_t r = x;
  MPI_Allreduce(&x, &r, 1, MPI_INT64_T, MPI_MAX, comm_);
  return r;
}

void Comm::max_inplace(std::vector<double>& xs) const {
  if (xs.empty()) return;
  MPI_Allreduce(MPI_IN_PLACE, xs.data(), static_cast<int>(xs.size()), MPI_DOUBLE, MPI_MAX, comm_);
}

void Comm::sum_inplace(std::vector<std::int64_t>& xs) const {
  if (xs.empty()) return;
  MPI_Allreduce(MPI_IN_PLACE, xs.data(), static_cast<int>(xs.size()), MPI_INT64_T, MPI_SUM, comm_);
}

void Comm::sum_inplace(std::vector<ExactAccumulator>& acc) const {
  if (acc.empty()) return;
  constexpr int L = ExactAccumulator::kLimbs;
  std::vector<std::int64_t> buf(acc.size() * (L + 1));
  for (size_t i = 0; i < acc.size(); ++i) {
    acc[i].normalize();  // limbs in [0, 2^32): the integer sum over ranks cannot overflow
    for (int k = 0; k < L; ++k) buf[i * (L + 1) + k] = acc[i].limbs()[k];
    buf[i * (L + 1) + L] = acc[i].flags();
  }
  MPI_Allreduce(MPI_IN_PLACE, buf.data(), static_cast<int>(buf.size()), MPI_INT64_T, MPI_SUM, comm_);
  for (size_t i = 0; i < acc.size(); ++i) {
    for (int k = 0; k < L; ++k) acc[i].limbs()[k] = buf[i * (L + 1) + k];
    acc[i].flags() = buf[i * (L + 1) + L];
    acc[i].normalize();
  }
}

bool Comm::any(bool flag) const {
  int f = flag ? 1 : 0, r = 0;
  MPI_Allreduce(&f, &r, 1, MPI_INT, MPI_MAX, comm_);
  return r != 0;
}

void Comm::barrier() const { MPI_Barrier(comm_); }

std::vector<char> Comm::gather_bytes(const std::vector<char>& mine) const {
  int n = static_cast<int>(mine.size());
  std::vector<int> counts(root() ? size_ : 0), displs;
  MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm_);
  std::vector<char> all;
  if (root()) {
    displs.resize(size_);
    int total = 0;
    for (int r = 0; r < size_; ++r) {
      displs[r] = total;
      total += counts[r];
    }
    all.resize(total);
  }
  MPI_Gatherv(mine.data(), n, MPI_CHAR, all.data(), counts.data(), displs.data(), MPI_CHAR, 0, comm_);
  return all;
}

std::vector<std::int64_t> Comm::alltoall_counts(const std::vector<std::int64_t>& send_bytes) const {
  std::vector<std::int64_t> recv(static_cast<size_t>(size_));
  MPI_Alltoall(send_bytes.data(), 1, MPI_INT64_T, recv.data(), 1, MPI_INT64_T, comm_);
  return recv;
}

namespace {

// Counts and displacements as MPI's ints.
void to_int_layout(const std::vector<std::int64_t>& bytes, std::vector<int>& count, std::vector<int>& disp) {
  count.resize(bytes.size());
  disp.resize(bytes.size());
  std::int64_t at = 0;
  for (size_t r = 0; r < bytes.size(); ++r) {
    if (at + bytes[r] > std::numeric_limits<int>::max())
      throw std::runtime_error("an all-to-all exchange of more than 2 GiB per rank");
    count[r] = static_cast<int>(bytes[r]);
    disp[r] = static_cast<int>(at);
    at += bytes[r];
  }
}

}  // namespace

void Comm::alltoallv_bytes(const void* send, const std::vector<std::int64_t>& send_bytes, void* recv,
                           const std::vector<std::int64_t>& recv_bytes) const {
  std::vector<int> scount, sdisp, rcount, rdisp;
  to_int_layout(send_bytes, scount, sdisp);
  to_int_layout(recv_bytes, rcount, rdisp);
  MPI_Alltoallv(send, scount.data(), sdisp.data(), MPI_BYTE, recv, rcount.data(), rdisp.data(), MPI_BYTE, comm_);
}

std::int64_t Comm::exscan(std::int64_t x) const {
  std::int64_t r = 0;
  MPI_Exscan(&x, &r, 1, MPI_INT64_T, MPI_SUM, comm_);
  return rank_ == 0 ? 0 : r;
}

}  // namespace pardem
