#include "ahrs/core/status.hpp"

namespace ahrs::core {

const char* status_text(Status s) {
  switch (s) {
    case Status::ok: return "ok";
    case Status::invalid_settings: return "a calibration setting is out of its range";
    case Status::too_few_samples: return "too few samples (at least 9, and at least the subset size)";
    case Status::capacity_exceeded: return "more samples than the dataset holds (4096)";
    case Status::degenerate_data:
      return "samples do not span three dimensions (identical, collinear or coplanar)";
    case Status::degenerate_solution:
      return "degenerate solution: I - K is nearly singular or every sample is corrected to one point";
    case Status::mirror_solution:
      return "mirror solution: a diagonal element of I - K is not positive (field reversed)";
    case Status::not_finite: return "a value is not finite";
    case Status::not_running: return "no calibration run is in progress";
    case Status::out_of_bounds: return "a parameter is outside its bounds";
  }
  return "unknown status";
}

}  // namespace ahrs::core
