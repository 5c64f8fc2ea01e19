#pragma once
// One particle's complete state as a plain row: the unit in which starting states, checkpoints
// and redistributions move particles between ranks (sent as bytes).
//
// The row's fields are listed once, in for_each_row_field(): name (the checkpoint dataset),
// description, the row member and the ParticleStore field it is copied from and to. Checkpoint
// reading and writing and the engine's rows in and out iterate that list.
#include <cstdint>

#include "pardem/core/fixed_point.hpp"
#include "pardem/core/types.hpp"
#include "pardem/particles/particle_store.hpp"

namespace pardem {

struct ParticleRow {
  GlobalId id = 0;
  std::uint32_t unused = 0;
  FixedPos pos{}, pos_ref{};  // fixed-point fractions of the box; pos_ref: at the last rebuild
  std::uint64_t key = 0;      // summation-order key of the last rebuild (0: compute one)
  double radius = 0, mass = 0, inertia = 0;
  Vec3 v = Vec3::Zero(), w = Vec3::Zero(), f = Vec3::Zero(), t = Vec3::Zero();
};

// fn(name, description, row member, store field) for every field of a row, in checkpoint order.
// The store field is a member pointer, or for the force and torque (which share one record per
// particle, ForceTorque) a function of the store and an index (store_element reads either).
template <class Fn>
void for_each_row_field(Fn&& fn) {
  fn("id", "particle id (row = id)", &ParticleRow::id, &ParticleStore::gid);
  fn("position", "position as fixed-point fraction of the box: x = L * u / 2^64", &ParticleRow::pos,
     &ParticleStore::pos);
  fn("position_ref", "position at the last neighbor-list rebuild (fixed point)", &ParticleRow::pos_ref,
     &ParticleStore::pos_ref);
  fn("key", "summation-order key of the last rebuild", &ParticleRow::key, &ParticleStore::key);
  fn("radius", "radius", &ParticleRow::radius, &ParticleStore::radius);
  fn("mass", "mass", &ParticleRow::mass, &ParticleStore::mass);
  fn("inertia", "moment of inertia", &ParticleRow::inertia, &ParticleStore::inertia);
  fn("velocity", "velocity (peculiar, full step)", &ParticleRow::v, &ParticleStore::v);
  fn("angular_velocity", "angular velocity (full step)", &ParticleRow::w, &ParticleStore::w);
  fn("force", "force of the last evaluation (starts the next step)", &ParticleRow::f,
     [](auto& s, Index i) { return s.force(i); });
  fn("torque", "torque of the last evaluation", &ParticleRow::t, [](auto& s, Index i) { return s.torque(i); });
}

// Element i of a store field as for_each_row_field names it (a reference, or a map of the record).
template <class S, class T>
decltype(auto) store_element(S& s, std::vector<T> ParticleStore::*field, Index i) {
  return (s.*field)[static_cast<size_t>(i)];
}
template <class S, class Get>
auto store_element(S& s, Get get, Index i) {
  return get(s, i);
}

// Store particle i as a row, and a row into store slot i (with the fields derived from it:
// half-step and predicted velocities equal to the full-step ones).
inline ParticleRow row_of_store(const ParticleStore& s, Index i) {
  ParticleRow r;
  for_each_row_field([&](const char*, const char*, auto row_member, auto store_field) {
    r.*row_member = store_element(s, store_field, i);
  });
  return r;
}
inline void store_row(ParticleStore& s, Index i, const ParticleRow& r) {
  for_each_row_field([&](const char*, const char*, auto row_member, auto store_field) {
    store_element(s, store_field, i) = r.*row_member;
  });
  s.vh[i] = s.vp[i] = r.v;
  s.wh[i] = s.wp[i] = r.w;
}

}  // namespace pardem
