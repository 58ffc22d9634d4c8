#include "export_option.hpp"

#include <iostream>
#include <stdexcept>

#include "ahrs/error.hpp"
#include "ahrs/export/export.hpp"

namespace ahrs::magcal {

void add_export_options(CLI::App* fit, ExportOptions& o) {
  fit->add_option("--format", o.format,
                  std::string("output: ") + exportcal::format_names() +
                      " (json: this project's result; ardupilot: a .parm file for Mission "
                      "Planner or MAVProxy; px4: a QGroundControl parameter file; c: a header)")
      ->check(CLI::IsMember({"json", "ardupilot", "px4", "c"}))
      ->capture_default_str();
  fit->add_option("--units", o.units,
                  "physical unit of mx, my, mz (gauss, mgauss, uT, nT); needed by ardupilot "
                  "and px4")
      ->check(CLI::IsMember({"gauss", "mgauss", "uT", "nT"}));
}

std::string fit_output(const ExportOptions& o, const nlohmann::ordered_json& result,
                       const std::string& file) {
  const auto format = exportcal::parse_format(o.format);
  if (!format || *format == exportcal::Format::json) return result.dump(2) + "\n";
  try {
    exportcal::Calibration cal =
        exportcal::calibration_from_json(nlohmann::json::parse(result.dump()));
    if (!o.units.empty()) {
      cal.gauss_per_unit = exportcal::gauss_per_unit(o.units).value_or(0.0);
      cal.unit_name = o.units;
    }
    cal.source = "magcal fit --method " + result.value("method", std::string("?")) + " of " +
                 (file == "-" ? std::string("standard input") : file) + ".";
    std::string text = exportcal::render(*format, cal);
    if (*format != exportcal::Format::c)
      std::cerr << "magcal: " << exportcal::rotation_note(exportcal::symmetric_form(cal))
                << std::endl;
    return text;
  } catch (const Error& e) {
    throw Error(Fault::input, std::string("fit --format ") + o.format + ": " + e.what() +
                                  (o.units.empty() ? " (give --units)" : ""));
  }
}

}  // namespace ahrs::magcal
