// magcal fit --format: the result as this project's JSON or exported for an autopilot or for
// plain firmware (daemon/export).
#pragma once
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

namespace ahrs::magcal {

struct ExportOptions {
  std::string format = "json";
  std::string units;  // the physical unit of mx, my, mz; needed by ardupilot and px4
};

void add_export_options(CLI::App* fit, ExportOptions& o);

// What magcal fit writes: the JSON as it is, or the export of its K and bias. Prints the
// rotation the symmetric forms drop on standard error. Throws ahrs::Error (input) when the
// result cannot be exported in that format (the reason named).
std::string fit_output(const ExportOptions& o, const nlohmann::ordered_json& result,
                       const std::string& file);

}  // namespace ahrs::magcal
