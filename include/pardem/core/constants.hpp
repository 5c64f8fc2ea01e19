#pragma once
// Mathematical constants and the sphere volume, once for every module.
namespace pardem {

constexpr double kPi = 3.14159265358979323846;

// Volume of a sphere of radius a (the same expression everywhere: sums of volumes are compared
// bitwise between modules).
inline double sphere_volume(double a) { return 4.0 / 3.0 * kPi * a * a * a; }

}  // namespace pardem
