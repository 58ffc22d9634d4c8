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

// error (Failable): Fault::input for unusable inputs, Fault::failed when the fit diverged.
struct YawVerticalFit : Failable {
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

// The horizontal and the vertical genes of the same vehicle fitted together, from `start`
// (fit_yaw_vertical's answer): Gauss-Newton with step halving over Δx0, Δx1, Δx2, k00, k10,
// k11, k20, k21 (k22 stays 0) on the magnitude residuals 1 - |X_i| of every sample and
// dip_weight·(c_i - sin I)² of those with a gravity direction. Fitted one after the other, the
// horizontal genes come from the magnitude with the vertical reading uncorrected, which on a
// sensor whose z axis picks up the horizontal field (k20, k21) and at a few degrees of tilt
// pulls them; fitted together the vertical reading is corrected while they are fitted. The
// default weight 9 (the dip residual three times the magnitude's) is the best of 0.09, 1, 9 and
// 100 on bench/limited_rotation's yaw-only data and on the rouv emulator's (bench/README, "The
// World Magnetic Model and a vehicle that can only yaw"). dip_rms_deg is the dip's, as
// fit_yaw_vertical's.
YawVerticalFit fit_yaw_joint(std::span<const Vec3d> normalised, std::span<const Vec3d> gravity,
                             const Genes9& start, double inclination_deg, double dip_weight = 9.0);

}  // namespace ahrs::est
