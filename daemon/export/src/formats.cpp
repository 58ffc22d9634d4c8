// The export formats' text (export.hpp). Values are written with 9 significant digits: both
// autopilots store these parameters as 32-bit floats, which 9 digits reproduce exactly.
#include <fmt/format.h>

#include <stdexcept>
#include <string>

#include "ahrs/export/export.hpp"

namespace ahrs::exportcal {
namespace {

struct FormatName {
  Format format;
  const char* name;
};
constexpr FormatName kFormats[] = {
    {Format::json, "json"}, {Format::ardupilot, "ardupilot"}, {Format::px4, "px4"}, {Format::c, "c"}};

std::string num(double v) { return fmt::format("{:.9g}", v); }

// A C float literal: always with a decimal point ("1.00000000f", never "1f").
std::string c_float(double v) { return fmt::format("{:#.9g}f", v); }

void require_gauss(const Calibration& cal, const char* format) {
  if (!(cal.gauss_per_unit > 0.0))
    throw Error(Fault::usage, std::string("--format ") + format +
                                  " needs the physical unit of the magnetometer data (gauss, "
                                  "mgauss, uT or nT)");
}

// What the symmetric form costs, as comment lines after `lead`.
std::string rotation_comment(const SymmetricForm& s, const char* lead) {
  return fmt::format("{} {}\n", lead, rotation_note(s));
}

std::string render_ardupilot(const Calibration& cal, const SymmetricForm& s) {
  require_gauss(cal, "ardupilot");
  std::string t;
  t += "# Compass calibration from ahrsbench, for ArduPilot (COMPASS_*: the first compass).\n";
  t += "# Load it with Mission Planner (Config, Full Parameter List, Load from file) or MAVProxy\n";
  t += "# (param load FILE). " + cal.source + "\n";
  t += "# ArduPilot corrects field = M * (COMPASS_SCALE * (raw + COMPASS_OFS)), raw in milligauss,\n";
  t += "# M symmetric from COMPASS_DIA (diagonal) and COMPASS_ODI (xy, xz, yz).\n";
  t += rotation_comment(s, "#");
  const char* axes = "XYZ";
  for (int i = 0; i < 3; ++i)  // ArduPilot adds the offset: minus ours, in milligauss
    t += fmt::format("COMPASS_OFS_{},{}\n", axes[i], num(-s.offset_gauss[i] * 1000.0));
  for (int i = 0; i < 3; ++i) t += fmt::format("COMPASS_DIA_{},{}\n", axes[i], num(s.S[i][i]));
  t += fmt::format("COMPASS_ODI_X,{}\n", num(s.S[0][1]));
  t += fmt::format("COMPASS_ODI_Y,{}\n", num(s.S[0][2]));
  t += fmt::format("COMPASS_ODI_Z,{}\n", num(s.S[1][2]));
  t += "COMPASS_SCALE,1\n";
  return t;
}

std::string render_px4(const Calibration& cal, const SymmetricForm& s) {
  require_gauss(cal, "px4");
  std::string t;
  // QGroundControl's parameter file: '#' comments, then tab-separated vehicle id, component
  // id, name, value, MAVLink type (9: REAL32).
  t += "# Onboard parameters for Vehicle 1\n";
  t += "# Compass calibration from ahrsbench, for PX4 (CAL_MAG0_*: the first magnetometer).\n";
  t += "# " + cal.source + "\n";
  t += "# PX4 corrects field = S * (raw - CAL_MAG0_OFF), raw in gauss, S symmetric from\n";
  t += "# CAL_MAG0_xSCALE (diagonal) and CAL_MAG0_XODIAG, YODIAG, ZODIAG (xy, xz, yz).\n";
  t += "# CAL_MAG0_ID must already name the vehicle's sensor (it is not written here).\n";
  t += rotation_comment(s, "#");
  t += "#\n# Vehicle-Id\tComponent-Id\tName\tValue\tType\n";
  auto param = [&t](const char* name, double v) {
    t += fmt::format("1\t1\t{}\t{}\t9\n", name, num(v));
  };
  param("CAL_MAG0_XOFF", s.offset_gauss[0]);
  param("CAL_MAG0_YOFF", s.offset_gauss[1]);
  param("CAL_MAG0_ZOFF", s.offset_gauss[2]);
  param("CAL_MAG0_XSCALE", s.S[0][0]);
  param("CAL_MAG0_YSCALE", s.S[1][1]);
  param("CAL_MAG0_ZSCALE", s.S[2][2]);
  param("CAL_MAG0_XODIAG", s.S[0][1]);
  param("CAL_MAG0_YODIAG", s.S[0][2]);
  param("CAL_MAG0_ZODIAG", s.S[1][2]);
  return t;
}

// Firmware can apply any matrix: the exact lower-triangular form, no rotation dropped.
std::string render_c(const Calibration& cal, const SymmetricForm& s) {
  const std::string unit = cal.unit_name.empty() ? "the recording's units" : cal.unit_name;
  std::string t;
  t += "/* Magnetometer calibration from ahrsbench. " + cal.source + "\n";
  t += " * corrected = AHRS_MAG_MATRIX * (raw - AHRS_MAG_OFFSET), raw and the offset in " + unit +
       ";\n";
  t += " * |corrected| is about 1 (the field's direction is what counts). Exactly the project's\n";
  t += " * correction D - K*D - bias with AHRS_MAG_MATRIX = I - K (lower-triangular) and\n";
  t += " * AHRS_MAG_OFFSET = (I - K)^-1 * bias: no rotation is dropped. */\n";
  t += "#ifndef AHRS_MAG_CALIBRATION_H\n#define AHRS_MAG_CALIBRATION_H\n\n";
  t += fmt::format("static const float AHRS_MAG_OFFSET[3] = {{{}, {}, {}}};\n",
                   c_float(s.offset_units[0]), c_float(s.offset_units[1]),
                   c_float(s.offset_units[2]));
  t += "static const float AHRS_MAG_MATRIX[3][3] = {\n";
  for (int r = 0; r < 3; ++r) {
    t += "    {";
    for (int c = 0; c < 3; ++c)
      t += c_float((r == c ? 1.0 : 0.0) - cal.K[r][c]) + (c < 2 ? ", " : "");
    t += r < 2 ? "},\n" : "}};\n";
  }
  t += "\n#endif /* AHRS_MAG_CALIBRATION_H */\n";
  return t;
}

}  // namespace

std::optional<Format> parse_format(std::string_view name) {
  for (const FormatName& f : kFormats)
    if (name == f.name) return f.format;
  return std::nullopt;
}

const char* format_name(Format f) {
  for (const FormatName& n : kFormats)
    if (n.format == f) return n.name;
  return "?";
}

const char* format_names() { return "json, ardupilot, px4, c"; }

std::optional<double> gauss_per_unit(std::string_view unit) {
  if (unit == "gauss" || unit == "G") return 1.0;
  if (unit == "mgauss" || unit == "mG") return 1e-3;
  if (unit == "uT" || unit == "ut" || unit == "µT") return 1e-2;
  if (unit == "nT" || unit == "nt") return 1e-5;
  return std::nullopt;
}

std::string rotation_note(const SymmetricForm& s) {
  if (s.rotation_deg == 0.0)
    return "the symmetric soft-iron form is exact here (no rotation dropped)";
  return fmt::format(
      "the symmetric soft-iron form drops a rotation of {:.4f} deg about [{:.4f} {:.4f} {:.4f}] "
      "(the exact correction is that rotation applied after this one)",
      s.rotation_deg, s.axis[0], s.axis[1], s.axis[2]);
}

std::string render(Format f, const Calibration& cal) {
  const SymmetricForm s = symmetric_form(cal);
  switch (f) {
    case Format::ardupilot: return render_ardupilot(cal, s);
    case Format::px4: return render_px4(cal, s);
    case Format::c: return render_c(cal, s);
    case Format::json: break;
  }
  throw Error(Fault::internal, "render: json is the caller's own result");
}

}  // namespace ahrs::exportcal
