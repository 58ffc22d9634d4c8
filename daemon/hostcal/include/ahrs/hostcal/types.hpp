// Plain double vectors and matrices of the host interfaces (Eigen stays inside the sources).
#pragma once
#include <array>

namespace ahrs::hostcal {

using Vec3d = std::array<double, 3>;
using Mat3d = std::array<Vec3d, 3>;  // row-major: m[row][column]
using GeneVector = std::array<double, 9>;  // paper order {Δx0, Δx1, Δx2, k00, k10, k11, k20, k21, k22}

}  // namespace ahrs::hostcal
