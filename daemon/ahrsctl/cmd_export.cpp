#include "cmd_export.hpp"

#include <cstdio>
#include <iostream>
#include <stdexcept>

#include "ahrs/export/export.hpp"
#include "ahrs/hostcal/atomic_file.hpp"

namespace ahrs::ahrsctl {

std::shared_ptr<ExportOptions> add_export_options(CLI::App* calibration) {
  auto o = std::make_shared<ExportOptions>();
  calibration
      ->add_option("--format", o->format,
                   std::string("print the active calibration as ") + exportcal::format_names() +
                       " (ardupilot: a .parm file; px4: a QGroundControl parameter file; c: a "
                       "header)")
      ->check(CLI::IsMember({"json", "ardupilot", "px4", "c"}));
  calibration->add_option("--out", o->out, "with --format: write it to this file (atomically)");
  return o;
}

bool write_export(const ExportOptions& o, const ojson& r) {
  if (o.format.empty()) return false;
  const auto format = exportcal::parse_format(o.format);
  std::string text;
  if (*format == exportcal::Format::json) {
    text = r.dump(2) + "\n";
  } else {
    if (!r.contains("input_units"))
      throw Error(Fault::failed,
                  "board " + r.value("board", std::string("?")) + " has no calibration to export");
    try {
      const ojson& u = r["input_units"];
      exportcal::Calibration cal = exportcal::calibration_from_json(nlohmann::json::parse(u.dump()));
      const std::string unit = u.value("unit", std::string("uT"));
      cal.gauss_per_unit = exportcal::gauss_per_unit(unit).value_or(0.0);
      cal.unit_name = unit;
      const ojson& p = r["params"];
      if (p.contains("gene_mask") && p["gene_mask"].is_number() && p["gene_mask"] != 511)
        throw Error(Fault::input, "the board's calibration is the reduced model (gene_mask " +
                                      p["gene_mask"].dump() + "): an export needs all nine genes");
      cal.source = "Board " + r.value("board", std::string("?")) + ", " +
                   r.value("state", std::string("?")) + " calibration, dataset " +
                   (p.contains("dataset_id") ? p["dataset_id"].dump() : std::string("?")) + ".";
      text = exportcal::render(*format, cal);
      if (*format != exportcal::Format::c)
        std::fprintf(stderr, "ahrsctl: %s\n",
                     exportcal::rotation_note(exportcal::symmetric_form(cal)).c_str());
    } catch (const Error& e) {
      throw Error(Fault::failed, std::string("calibration --format ") + o.format + ": " + e.what());
    }
  }
  if (o.out.empty()) {
    std::cout << text << std::flush;
    return true;
  }
  try {
    hostcal::write_file_atomic(o.out, text);
  } catch (const Error& e) {
    throw Error(Fault::failed, e.what());
  }
  return true;
}

}  // namespace ahrs::ahrsctl
