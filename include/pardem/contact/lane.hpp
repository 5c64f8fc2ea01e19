#pragma once
// One contact as a contact law sees it: plain doubles in three-component vectors (L3), so that
// a law written once as a per-contact function runs on SIMD lanes when the batch loop
// (contact/batch.hpp) inlines it. Every operation is spelled out in a fixed order (dot products
// as (x + y) + z), and the build never contracts into FMAs (-ffp-contract=off), so a contact's
// bits are the same in a vector lane and in a scalar call.
#include <cmath>
#include <cstdint>

namespace pardem::contact {

struct L3 {
  double x, y, z;
};

inline L3 operator+(L3 a, L3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline L3 operator-(L3 a, L3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline L3 operator-(L3 a) { return {-a.x, -a.y, -a.z}; }
inline L3 operator*(double s, L3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline L3 operator*(L3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline double dot(L3 a, L3 b) { return (a.x * b.x + a.y * b.y) + a.z * b.z; }
inline L3 cross(L3 a, L3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
// A select, not a branch: both sides are computed, so loops over lanes stay vectorised.
inline L3 select(bool c, L3 a, L3 b) { return {c ? a.x : b.x, c ? a.y : b.y, c ? a.z : b.z}; }

// What a law reads of one pair (i, j): d = x_i - x_j through the periodic image, r2 = |d|^2 <
// (a_i + a_j)^2; velocity differences and angular velocities at the predicted full step (p) and
// at the half step (h); the tangential spring xi (oriented i -> j). Frictionless laws read only
// d, r2, ai, aj and dvp.
struct ContactIn {
  L3 d;
  double r2, ai, aj;
  L3 dvp, dvh;
  L3 wpi, wpj, whi, whj;
  L3 xi;
};

// What it returns: the force on i (j receives -f), both torques, the unit normal from j to i,
// the tangential force on i, the normal force (positive repulsive), the overlap, the updated
// spring and whether the Coulomb limit was reached this step.
struct ContactOut {
  L3 f, ti, tj, n, ft, xi;
  double fn, delta;
  bool sliding;
};

// What a law's stages pass on (contact/batch.hpp runs them one after another over a batch).
struct NormalPart {
  L3 n;             // unit normal from j to i
  double delta, fn;  // overlap, normal force
};
// A frictionless law's result from its normal part: no tangential force or torques, the spring as it
// was, every contact sliding (shared by the laws' Friction = false variants).
__attribute__((always_inline)) inline ContactOut frictionless_out(const NormalPart& q, const ContactIn& c) {
  ContactOut o;
  o.n = q.n;
  o.fn = q.fn;
  o.delta = q.delta;
  o.f = q.fn * q.n;
  o.ft = {0.0, 0.0, 0.0};
  o.xi = c.xi;
  o.ti = o.tj = o.ft;
  o.sliding = true;
  return o;
}
struct Rotation {
  L3 proj;       // the old spring projected into the tangent plane
  double scale;  // the factor that restores its length
  double xi2;    // its old length squared
};
struct SpringPart {
  L3 xi, ft;  // the grown spring and its force before the Coulomb limit
  L3 vt_p;    // the predicted tangential velocity of the contact point
};
struct Coulomb {
  double factor;       // of the tangential force: 1, or the limit over its length when sliding
  std::int64_t slide;  // 1 when sliding (not a bool: GCC 12 does not vectorise a loop over bools)
};

// The rolling and torsion springs of a contact (contact/rolling_torsion.hpp): the rolling spring
// in the tangent plane, the torsion spring's length along n. Neither changes sign when i and j are
// swapped (their velocities do not), unlike xi.
struct RollSprings {
  L3 xr;
  double xo;
};
// What the rolling stage returns: the updated springs and the torques it adds (on i; j gets -t).
struct RollPart {
  RollSprings springs;
  L3 t;
};

}  // namespace pardem::contact
