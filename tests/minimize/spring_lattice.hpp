#pragma once
// A physical objective that needs no DEM engine: a simple-cubic network of n^3 nodes in a
// periodic box (spacing a), harmonic springs k (|d| - l0)^2 / 2 to the six lattice neighbours,
// rest length l0 < a (every spring stretched). Its minimum is known: each winding chain of n
// bonds spans n a > n l0, so by Jensen E >= 3 n^3 k (a - l0)^2 / 2, with equality exactly for the
// straight, uniform lattice (any translation). Nodes are split over ranks in contiguous id ranges.
#include <mpi.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "pardem/core/exact_sum.hpp"
#include "pardem/minimize/minimizer.hpp"

namespace pardem::test {

class SpringLattice : public minimize::Objective {
 public:
  static constexpr double a = 1.0, l0 = 0.9, k = 1.0;

  SpringLattice(const Comm& comm, int n, double disorder) : comm_(comm), n_(n) {
    const long total = static_cast<long>(n) * n * n;
    begin_ = total * comm.rank() / comm.size();
    end_ = total * (comm.rank() + 1) / comm.size();
    ref_.resize(3 * total);
    std::uint64_t s = 12345;
    for (long id = 0; id < total; ++id) {
      const long c[3] = {id % n, (id / n) % n, id / (static_cast<long>(n) * n)};
      for (int d = 0; d < 3; ++d) {  // a fixed pseudo-random disorder, the same on every rank
        s = s * 6364136223846793005ULL + 1442695040888963407ULL;
        const double r = static_cast<double>(s >> 11) / 9007199254740992.0 - 0.5;
        ref_[3 * id + d] = a * c[d] + disorder * a * r;
      }
    }
    counts_.resize(comm.size());
    displs_.resize(comm.size());
    for (int r = 0; r < comm.size(); ++r) {
      const long b = total * r / comm.size(), e = total * (r + 1) / comm.size();
      counts_[r] = static_cast<int>(3 * (e - b));
      displs_[r] = static_cast<int>(3 * b);
    }
  }

  std::size_t n_owned() const override { return static_cast<std::size_t>(end_ - begin_); }
  double force_scale() const override { return force_scale_; }
  double stiffness_bound() const override { return 12.0 * k; }  // Gershgorin: 2 x six springs
  const std::vector<double>& last_positions() const { return last_; }
  long total() const { return static_cast<long>(n_) * n_ * n_; }
  double box() const { return n_ * a; }

  // Positions of all nodes (reference + u), every rank.
  std::vector<double> positions(const double* u) const {
    std::vector<double> all(ref_.size());
    MPI_Allgatherv(u, counts_[comm_.rank()], MPI_DOUBLE, all.data(), counts_.data(), displs_.data(), MPI_DOUBLE,
                   comm_.raw());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] += ref_[i];
    return all;
  }

  long neighbour(long id, int axis, int dir) const {
    long c[3] = {id % n_, (id / n_) % n_, id / (static_cast<long>(n_) * n_)};
    c[axis] = (c[axis] + dir + n_) % n_;
    return c[0] + n_ * (c[1] + n_ * c[2]);
  }

  // Minimum-image bond vector from i to j.
  void bond(const std::vector<double>& x, long i, long j, double d[3]) const {
    for (int c = 0; c < 3; ++c) {
      d[c] = x[3 * j + c] - x[3 * i + c];
      d[c] -= box() * std::nearbyint(d[c] / box());
    }
  }

  double evaluate(const double* u, double* gradient) override {
    last_ = positions(u);
    const std::vector<double>& x = last_;
    std::vector<ExactAccumulator> acc(2);  // energy, sum of tensions
    for (long i = begin_; i < end_; ++i) {
      double* g = gradient + 3 * (i - begin_);
      g[0] = g[1] = g[2] = 0.0;
      for (int axis = 0; axis < 3; ++axis)
        for (int dir : {-1, 1}) {  // a fixed order: the sum is the same bits on any partition
          double d[3];
          bond(x, i, neighbour(i, axis, dir), d);
          const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
          const double tension = k * (len - l0);
          for (int c = 0; c < 3; ++c) g[c] -= tension * d[c] / len;
          if (dir == 1) {  // each bond counted once, by its lower end along the axis
            acc[0].add(0.5 * tension * (len - l0));
            acc[1].add(std::fabs(tension));
          }
        }
    }
    comm_.sum_inplace(acc);
    force_scale_ = acc[1].value() / (3.0 * total());
    return acc[0].value();
  }

 private:
  Comm comm_;
  int n_;
  long begin_ = 0, end_ = 0;
  std::vector<double> ref_, last_;
  std::vector<int> counts_, displs_;
  double force_scale_ = 0.0;
};

}  // namespace pardem::test
