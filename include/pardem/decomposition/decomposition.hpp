#pragma once
// Which rank owns which part of the box. The halo and the neighbor lists only ask the questions
// below, so a graph (METIS) partition can replace the Cartesian grid without touching them.
// Regions are defined in fractional coordinates: they follow the affine deformation of the box.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "pardem/core/fixed_point.hpp"
#include "pardem/core/types.hpp"
#include "pardem/parallel/comm.hpp"

namespace pardem {

class Decomposition {
 public:
  virtual ~Decomposition() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  virtual int owner(const FixedPos& p) const = 0;
  // The other ranks whose region, grown by halo[a] (a fraction of the box length per axis),
  // contains p: the ranks that need p as a ghost. Appends to out (no duplicates).
  virtual void halo_ranks(const FixedPos& p, const std::array<double, 3>& halo, std::vector<int>& out) const = 0;
  // The ranks this rank exchanges particles with (a symmetric relation, sorted, self excluded).
  virtual const std::vector<int>& neighbor_ranks() const = 0;
  // An interval that holds this rank's region along an axis: fractional [begin, begin + width),
  // cyclic (the region itself for the grid; the cells' bounding interval for a graph partition).
  virtual void extent(int axis, double& begin, double& width) const = 0;
  // Throws Error if a halo this wide would need ghosts from beyond the adjacent regions.
  virtual void check_halo(const std::array<double, 3>& halo) const = 0;
  virtual std::string describe() const = 0;
  // Collective: a new decomposition balanced for the measured work of this rank's n owned
  // particles (pos, work), or null if this kind does not rebalance (the grid).
  virtual std::unique_ptr<Decomposition> rebalanced(const Comm& comm, const FixedPos* pos, const std::int64_t* work,
                                                    Index n) const {
    (void)comm, (void)pos, (void)work, (void)n;
    return nullptr;
  }
};

// A px * py * pz grid of equal slabs (in fractional coordinates).
class CartesianDecomposition : public Decomposition {
 public:
  CartesianDecomposition(int rank, const std::array<int, 3>& dims);

  // The grid with the smallest halo volume for n ranks, whose regions stay at least `halo_length`
  // wide when the box is as small as `smallest_box` (per axis). Throws Error if none fits.
  static std::array<int, 3> choose_dims(int nranks, const Vec3& smallest_box, double halo_length);

  int rank() const override { return rank_; }
  int size() const override { return dims_[0] * dims_[1] * dims_[2]; }
  int owner(const FixedPos& p) const override;
  void halo_ranks(const FixedPos& p, const std::array<double, 3>& halo, std::vector<int>& out) const override;
  const std::vector<int>& neighbor_ranks() const override { return neighbors_; }
  void extent(int axis, double& begin, double& width) const override;
  void check_halo(const std::array<double, 3>& halo) const override;
  std::string describe() const override;
  const std::array<int, 3>& dims() const { return dims_; }

 private:
  int rank_of(const std::array<int, 3>& c) const;
  std::array<int, 3> dims_;
  std::array<int, 3> coord_;
  int rank_;
  std::vector<int> neighbors_;
};

}  // namespace pardem
