// The vertical axis of a vehicle that can only yaw. The reduced model (kYawGenes) calibrates the
// horizontal axes from the magnitude; the vertical hard iron (and the vertical axis's pick-up of
// the horizontal ones, k20 and k21) cannot come from the magnitude of level data, but it does
// from the dip once the inclination is known (the World Magnetic Model at the place): every
// sample's corrected field must make the angle 90° - I with its accelerometer's gravity.
#pragma once
#include <span>
#include <string>

#include "ahrs/estimators/estimators.hpp"

namespace ahrs::est {

struct YawVerticalFit {
  std::string error;   // empty on success
  Genes9 genes{};      // the horizontal genes as given, with Δx2, k20, k21 fitted (k22 stays 0)
  int iterations = 0;
  double dip_rms_deg = 0.0;  // rms of (dip - inclination) over the samples used
  int samples = 0;           // samples with a gravity direction
};

// Gauss-Newton on r_i = (X_i·ĝ_i)/|X_i| - sin I over the samples with a gravity direction
// (zero vectors are skipped), X_i the correction of normalised[i] by the genes; k22 stays 0: on
// level data the vertical scale and offset are one unknown (the vertical reading hardly
// changes), and the offset alone fixes the level field.
YawVerticalFit fit_yaw_vertical(std::span<const Vec3d> normalised, std::span<const Vec3d> gravity,
                                const Genes9& horizontal, double inclination_deg);

}  // namespace ahrs::est
