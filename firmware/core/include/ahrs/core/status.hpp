// Status codes of the calibration core. Functions return one of these; the first error wins.
#pragma once
#include <cstdint>

namespace ahrs::core {

enum class Status : uint8_t {
  ok = 0,
  invalid_settings = 1,     // a GA setting is out of its documented range
  too_few_samples = 2,      // fewer than 9 samples: nine unknowns need at least nine equations
  capacity_exceeded = 3,    // more samples than the static dataset holds
  degenerate_data = 4,      // samples (nearly) identical or coplanar: the sphere fit is singular
  degenerate_solution = 5,  // I - K (nearly) singular, or every sample corrected to one point
  mirror_solution = 6,      // a diagonal element of I - K is not positive: the field is reversed
  not_finite = 7,           // a NaN or infinity appeared in the data or the result
  not_running = 8,          // a GA step or finish without a successful start
  out_of_bounds = 9,        // a gene or uploaded parameter outside its bounds
};

// Short English sentence for a status, for logs and tools (static storage, never null).
const char* status_text(Status s);
// Its identifier ("mirror_solution"), for JSON and messages; "unknown" for a value not listed.
const char* status_name(Status s);

}  // namespace ahrs::core
