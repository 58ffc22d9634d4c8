// Correction parameters in the project's one convention, corrected = D - K·D - bias with K
// lower-triangular, and their conversion between the GA's normalised units and input units.
//
// The GA works on n = (D/u - c)/s (u input units per count, centre c and scale s in counts).
// With A = I - K_g and genes bias ΔX_g:
//   A·n - ΔX_g = (A/(s·u))·D - (A·c/s + ΔX_g),
// so in input units  I - K_in = A/(s·u)  and  bias_in = A·c/s + ΔX_g,  and |D - K_in·D - bias_in|
// equals the GA's |corrected| (≈ 1) for the samples as given. All of it in double, on the host.
#pragma once
#include <optional>

#include "ahrs/core/dataset.hpp"
#include "ahrs/core/normalise.hpp"
#include "ahrs/hostcal/types.hpp"

namespace ahrs::hostcal {

struct Correction {
  Mat3d K{};     // lower-triangular
  Vec3d bias{};  // in the units of D
};

// The genes as a Correction in normalised units, and back (entries above K's diagonal dropped).
Correction genes_to_correction(const GeneVector& g);
GeneVector correction_to_genes(const Correction& c);

// Normalised genes to input units and back, as above.
Correction genes_to_input(const GeneVector& g, const core::Normalisation& n, double unit);
GeneVector input_to_genes(const Correction& c, const core::Normalisation& n, double unit);

// D - K·D - bias.
Vec3d apply_correction(const Correction& c, const Vec3d& d);

// (I + K_d)⁻¹ for a lower-triangular distortion K_d, itself lower-triangular.
Mat3d inverse_i_plus(const Mat3d& k);

// The dip (the corrected field's angle below the horizontal) from the accelerometer, degrees:
// asin of the mean dip sine over the samples whose acceleration is within accel_tolerance g of
// 1 g (core::dataset_fitness). nullopt without such a sample. Compared with the World Magnetic
// Model's inclination it is a plausibility check of the vertical axis, which the field's
// magnitude alone cannot give.
std::optional<double> accelerometer_dip_deg(const GeneVector& g, const core::Dataset& data,
                                            const core::Normalisation& n, float accel_tolerance);

}  // namespace ahrs::hostcal
