#pragma once
// Basic types shared by every module.
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products
#include <cstdint>

namespace pardem {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using GlobalId = std::uint32_t;  // particle identity, stable for the whole run and across restarts
using Index = std::int32_t;      // index into one rank's particle store

}  // namespace pardem
