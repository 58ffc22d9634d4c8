// Shared by the estimators: input checks and the fitness summary, in double precision.
#pragma once
#include <span>
#include <string>

#include "ahrs/estimators/estimators.hpp"

namespace ahrs::est::detail {

// Empty, or why the samples cannot be fitted: fewer than `minimum`, or one not finite (naming it).
std::string check_samples(std::span<const Vec3d> samples, std::size_t minimum);

// Fills fit.sse, fit.rms and fit.mean_abs for fit.genes over the samples.
void summarise(Fit& fit, std::span<const Vec3d> samples);

// %.6g of v, for messages.
std::string num(double v);

}  // namespace ahrs::est::detail
