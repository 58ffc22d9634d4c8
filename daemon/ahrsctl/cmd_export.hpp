// ahrsctl calibration --format F [--out FILE]: the board's active calibration exported for an
// autopilot or plain firmware (daemon/export), from ahrsd's input_units (µT).
#pragma once
#include <memory>
#include <string>

#include "commands.hpp"

namespace ahrs::ahrsctl {

struct ExportOptions {
  std::string format;  // empty: today's text (or --json)
  std::string out;     // empty: standard output
};

std::shared_ptr<ExportOptions> add_export_options(CLI::App* calibration);

// Writes the export of the `calibration` reply r when o.format is set; false when it is not.
// Throws ahrs::Error (failed: exit 1) when the board has no calibration or it cannot be exported.
bool write_export(const ExportOptions& o, const ojson& r);

}  // namespace ahrs::ahrsctl
