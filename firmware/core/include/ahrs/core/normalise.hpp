// Normalisation: the fitness assumes a unit field, so samples in any unit (counts, µT, gauss) are
// first mapped to unit scale: n = (counts - centre) / scale.
//
// The centre and scale come from a closed-form least-squares sphere fit (never from the data mean
// or the min/max midpoint, which are far off when coverage is partial), or the scale from a given
// field strength. The fit runs in double with a fixed order of operations: IEEE double is exact
// and identical on the host and on the Cortex-M4F (where it is done in software), so the
// constants are bit-identical on both.
#pragma once
#include "ahrs/core/dataset.hpp"
#include "ahrs/core/model.hpp"
#include "ahrs/core/status.hpp"

namespace ahrs::core {

struct Normalisation {
  float centre[3];  // counts
  float scale;      // counts per unit field
};

// Sphere fit of the dataset's magnetometer counts. degenerate_data when the samples do not span
// three dimensions (identical, collinear or coplanar) or the fitted radius is not positive.
[[nodiscard]] Status normalise_sphere_fit(const Dataset& data, Normalisation& out);

// As above, but the scale is the given field strength in counts (e.g. from --field).
[[nodiscard]] Status normalise_with_field(const Dataset& data, float field_counts,
                                          Normalisation& out);

// One sample in normalised units. inv_scale = 1.0f / scale, computed once by the caller.
inline Vec3f normalised(const Normalisation& n, float inv_scale, const RawSample& s) {
  return Vec3f{(static_cast<float>(s.mag[0]) - n.centre[0]) * inv_scale,
               (static_cast<float>(s.mag[1]) - n.centre[1]) * inv_scale,
               (static_cast<float>(s.mag[2]) - n.centre[2]) * inv_scale};
}

}  // namespace ahrs::core
