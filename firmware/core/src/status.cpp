#include "ahrs/core/status.hpp"

namespace ahrs::core {

namespace {

struct StatusInfo {
  Status status;
  const char* name;  // the identifier, as JSON and the tools write it
  const char* text;
};

// Every status once: its identifier and its sentence.
constexpr StatusInfo kStatuses[] = {
    {Status::ok, "ok", "ok"},
    {Status::invalid_settings, "invalid_settings", "a calibration setting is out of its range"},
    {Status::too_few_samples, "too_few_samples",
     "too few samples (at least 9, and at least the subset size)"},
    {Status::capacity_exceeded, "capacity_exceeded", "more samples than the dataset holds (4096)"},
    {Status::degenerate_data, "degenerate_data",
     "samples do not span three dimensions (identical, collinear or coplanar)"},
    {Status::degenerate_solution, "degenerate_solution",
     "degenerate solution: I - K is nearly singular or every sample is corrected to one point"},
    {Status::mirror_solution, "mirror_solution",
     "mirror solution: a diagonal element of I - K is not positive (field reversed)"},
    {Status::not_finite, "not_finite", "a value is not finite"},
    {Status::not_running, "not_running", "no calibration run is in progress"},
    {Status::out_of_bounds, "out_of_bounds", "a parameter is outside its bounds"},
};

constexpr const StatusInfo* find(Status s) {
  for (const StatusInfo& i : kStatuses)
    if (i.status == s) return &i;
  return nullptr;
}

// The enum's own list, as a switch without a default: -Wswitch (an error in every build) names an
// enumerator left out here, and the static_assert below one left out of the table.
constexpr bool is_enumerator(Status s) {
  switch (s) {
    case Status::ok:
    case Status::invalid_settings:
    case Status::too_few_samples:
    case Status::capacity_exceeded:
    case Status::degenerate_data:
    case Status::degenerate_solution:
    case Status::mirror_solution:
    case Status::not_finite:
    case Status::not_running:
    case Status::out_of_bounds:
      return true;
  }
  return false;
}

constexpr bool table_is_the_enum() {
  for (unsigned v = 0; v < 256; ++v) {
    const auto s = static_cast<Status>(v);
    if (is_enumerator(s) != (find(s) != nullptr)) return false;
  }
  return true;
}
static_assert(table_is_the_enum(), "kStatuses lists every status, and nothing else");

}  // namespace

const char* status_text(Status s) {
  const StatusInfo* i = find(s);
  return i != nullptr ? i->text : "unknown status";
}

const char* status_name(Status s) {
  const StatusInfo* i = find(s);
  return i != nullptr ? i->name : "unknown";
}

}  // namespace ahrs::core
