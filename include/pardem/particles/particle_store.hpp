#pragma once
// Struct-of-arrays particle storage of one rank: owned particles in [0, n_owned), ghosts (copies
// of other ranks' particles near this rank's region) in [n_owned, size()).
// Every per-particle field is listed once in visit(), tagged with the communications it takes
// part in; packing, migration, permutation and resizing are written once over that list.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "pardem/core/fixed_point.hpp"
#include "pardem/core/memory.hpp"
#include "pardem/core/types.hpp"

namespace pardem {

// Which communication a field travels in.
enum FieldGroup : unsigned {
  kExchange = 1u,        // migration of an owned particle to its new owner: the whole state
  kBorder = 2u,          // creation of a ghost at a neighbor-list rebuild
  kForward = 4u,         // per-step ghost update (always)
  kForwardFriction = 8u  // per-step ghost update, only when the scene has friction
};

// A particle's force and torque of the last evaluation, each padded to 32 bytes {x, y, z, 0}:
// the force loop sums straight into these records (one cache line per partner, a 4-wide addition
// per vector; the pads take 0 + 0 and are never read), with no copy of its own beside the store.
struct alignas(64) ForceTorque {
  double f[3] = {0.0, 0.0, 0.0};
  double pad_f = 0.0;
  double t[3] = {0.0, 0.0, 0.0};
  double pad_t = 0.0;
};
static_assert(sizeof(ForceTorque) == 64 && offsetof(ForceTorque, t) == 32, "f and t: the two halves of a line");

struct ParticleStore {
  Index n_owned = 0;

  std::vector<GlobalId> gid;
  std::vector<std::uint64_t> key;             // summation order (spatial code << 32 | gid), set at rebuild
  std::vector<FixedPos> pos;                  // fractional position, fixed point
  std::vector<FixedPos> pos_ref;              // position at the last neighbor-list rebuild (owned)
  std::vector<double> radius, mass, inertia;  // (no inverses: the kick divides, ParticleKick)
  std::vector<Vec3> v, w;                     // full-step translational and angular velocity (owned)
  std::vector<Vec3> vh, wh;                   // half-step velocities: tangential spring increment
  std::vector<Vec3> vp, wp;                   // predicted full-step velocities: dissipative forces
  std::vector<ForceTorque> force_torque;      // force(i), torque(i)

  template <class Fn>
  void visit(Fn&& fn) {
    fn(gid, kExchange | kBorder);
    fn(key, kExchange | kBorder);
    fn(pos, kExchange | kBorder | kForward);
    fn(pos_ref, kExchange);
    fn(radius, kExchange | kBorder);
    fn(mass, kExchange | kBorder);
    fn(inertia, kExchange);
    fn(v, kExchange);
    fn(w, kExchange);
    fn(vh, kExchange | kBorder | kForwardFriction);
    fn(wh, kExchange | kBorder | kForwardFriction);
    fn(vp, kExchange | kBorder | kForward);
    fn(wp, kExchange | kBorder | kForwardFriction);
    fn(force_torque, kExchange);
  }

  Eigen::Map<Vec3> force(Index i) { return Eigen::Map<Vec3>(force_torque[static_cast<size_t>(i)].f); }
  Eigen::Map<Vec3> torque(Index i) { return Eigen::Map<Vec3>(force_torque[static_cast<size_t>(i)].t); }
  Eigen::Map<const Vec3> force(Index i) const { return Eigen::Map<const Vec3>(force_torque[static_cast<size_t>(i)].f); }
  Eigen::Map<const Vec3> torque(Index i) const {
    return Eigen::Map<const Vec3>(force_torque[static_cast<size_t>(i)].t);
  }

  Index size() const { return static_cast<Index>(gid.size()); }
  Index n_ghost() const { return size() - n_owned; }
  bool owned(Index i) const { return i < n_owned; }

  void resize(Index n) {
    visit([n](auto& field, unsigned) { resize_sparingly(field, static_cast<size_t>(n)); });
  }
  void drop_ghosts() { resize(n_owned); }
  // Bytes held by the fields (owned and ghost particles, and the vectors' spare capacity).
  size_t bytes() const {
    size_t n = 0;  // (visit does not change the fields; it is not const only for its other callers)
    const_cast<ParticleStore*>(this)->visit([&](const auto& field, unsigned) { n += bytes_of(field); });
    return n;
  }

  // Bytes of one particle in the given groups.
  size_t packed_size(unsigned groups) {
    size_t n = 0;
    visit([&](auto& field, unsigned g) {
      if (g & groups) n += sizeof(field[0]);
    });
    return n;
  }
  // Appends particle i's fields of the given groups to buf.
  void pack(Index i, unsigned groups, std::vector<char>& buf) {
    visit([&](auto& field, unsigned g) {
      if (!(g & groups)) return;
      const size_t at = buf.size();
      buf.resize(at + sizeof(field[0]));
      std::memcpy(buf.data() + at, &field[i], sizeof(field[0]));
    });
  }
  // Reads particle i's fields of the given groups from src; returns the bytes consumed.
  size_t unpack(Index i, unsigned groups, const char* src) {
    size_t off = 0;
    visit([&](auto& field, unsigned g) {
      if (!(g & groups)) return;
      std::memcpy(static_cast<void*>(&field[i]), src + off, sizeof(field[0]));
      off += sizeof(field[0]);
    });
    return off;
  }
  // Field-major packing of many particles (the per-step ghost update): every field of the groups
  // for all of `list`, then the next field. unpack_range reads them into [begin, begin + count).
  void pack_list(const std::vector<Index>& list, unsigned groups, std::vector<char>& buf) {
    buf.resize(list.size() * packed_size(groups));
    char* out = buf.data();
    visit([&](auto& field, unsigned g) {
      if (!(g & groups)) return;
      using T = std::remove_reference_t<decltype(field[0])>;
      for (Index i : list) {
        std::memcpy(static_cast<void*>(out), &field[i], sizeof(T));
        out += sizeof(T);
      }
    });
  }
  void unpack_range(Index begin, Index count, unsigned groups, const char* src) {
    if (count == 0) return;  // src may be null, and &field[begin] past the end
    visit([&](auto& field, unsigned g) {
      if (!(g & groups)) return;
      using T = std::remove_reference_t<decltype(field[0])>;
      std::memcpy(static_cast<void*>(&field[begin]), src, sizeof(T) * static_cast<size_t>(count));
      src += sizeof(T) * static_cast<size_t>(count);
    });
  }
  // Reorders the owned range: new particle k is old particle order[k] (order has n_owned entries
  // or fewer: particles not listed are dropped). Ghosts are dropped.
  void permute_owned(const std::vector<Index>& order);
  // Copies particle `from` onto slot `to` (all fields).
  void copy(Index from, Index to) {
    visit([&](auto& field, unsigned) { field[to] = field[from]; });
  }
};

}  // namespace pardem
