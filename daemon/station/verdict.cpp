#include "verdict.hpp"

#include <cmath>
#include <cstdio>

#include "ahrs/core/model.hpp"

namespace ahrs::station {
namespace {

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

double number_at(const ojson& obj, const char* key) {
  return obj.contains(key) && obj[key].is_number() ? obj[key].get<double>() : NAN;
}

// The accelerometer's dip through the calibration against the model's inclination: the check of
// the vertical axis, which the field strength cannot give.
Problem dip_problem(const Profile& p, const ojson& ph) {
  const double dip = number_at(ph, "dip_deg");
  if (std::isnan(dip))
    return std::string("the result has no accelerometer dip to check against the World Magnetic "
                       "Model's inclination (limits.wmm.dip_tolerance_deg 0 if the product has no "
                       "accelerometer)");
  const double off = dip - p.wmm_inclination_deg;
  if (!(std::fabs(off) <= p.wmm_dip_tolerance_deg))
    return "dip " + fixed(dip, 2) + " deg from the accelerometer is " + fixed(off, 2) +
           " deg off the World Magnetic Model's inclination " + fixed(p.wmm_inclination_deg, 2) +
           " deg at " + p.wmm_location + " (tolerance " + fixed(p.wmm_dip_tolerance_deg, 2) +
           " deg): the board tilted on the fixture, or the vertical axis is wrong?";
  return std::nullopt;
}

}  // namespace

const char* step_name(Step s) {
  switch (s) {
    case Step::identify: return "identify";
    case Step::collect: return "collect";
    case Step::calibrate: return "calibrate";
    case Step::verify: return "verify";
    case Step::limits: return "limits";
    case Step::store: return "store";
    case Step::readback: return "readback";
    case Step::swing: return "swing";
    case Step::done: return "done";
  }
  return "?";
}

Problem identify_problem(const Profile& p, const ojson& info, const std::string& scan) {
  const std::string fw = info.value("firmware", "");
  if (fw != p.firmware)
    return "firmware " + (fw.empty() ? std::string("unknown") : fw) + " is not the profile's " +
           p.firmware + ": flash the right firmware first";
  const std::string model = info.value("sensor_model", "");
  if (!p.sensor_model.empty() && model != p.sensor_model)
    return "sensor " + model + " is not the profile's " + p.sensor_model + ": wrong product on the fixture";
  if (p.scan_required && scan.empty()) return "no label scanned for this unit (the profile requires one)";
  return std::nullopt;
}

Step step_of_calibrate_error(const std::string& code, const std::string& message) {
  if (code == "gate_refused")
    return message.find("cover") != std::string::npos ? Step::collect : Step::limits;
  if (message.find("timeout") != std::string::npos || message.find("timed out") != std::string::npos)
    return Step::collect;
  return Step::calibrate;
}

Problem verify_problem(const ojson& v) {
  if (v.value("identical", false)) return std::nullopt;
  std::string diff;
  for (const auto& d : v.value("differences", ojson::array()))
    diff += (diff.empty() ? "" : ", ") + d.get<std::string>();
  return "the host's replay of the calibration differs from the board's result (DIFFERENT" +
         (diff.empty() ? std::string() : ": " + diff) + "): it was not stored";
}

Problem limits_problem(const Profile& p, const ojson& res) {
  const double coverage = number_at(res, "coverage");
  if (p.min_coverage > 0 && !(coverage >= p.min_coverage))
    return "the samples cover " + fixed(100 * coverage, 0) + " % of the field directions, under the "
           "profile's " + fixed(100 * p.min_coverage, 0) + " %: turn the board through more directions";
  if (p.require_all_genes && res.value("gene_mask", unsigned{core::kAllGenes}) != core::kAllGenes)
    return "only a reduced model was fitted (not all nine parameters): the board was not tilted enough";
  if (!res.contains("physical")) return "the result has no physical figures";
  const ojson& ph = res["physical"];
  const double resid = number_at(ph, "residual_rms_percent");
  if (!(resid <= p.residual_max_percent))
    return "residual " + fixed(resid, 2) + " % of the field is over the limit of " +
           fixed(p.residual_max_percent, 2) + " %";
  double hi2 = 0;
  for (const auto& v : ph.value("hard_iron_ut", ojson::array())) hi2 += v.get<double>() * v.get<double>();
  if (!(std::sqrt(hi2) <= p.hard_iron_max_ut))
    return "hard iron " + fixed(std::sqrt(hi2), 1) + " uT is over the limit of " +
           fixed(p.hard_iron_max_ut, 1) + " uT: a magnetised part near the sensor?";
  const double field = number_at(ph, "field_ut");
  if (!(field >= p.field_min_ut && field <= p.field_max_ut))
    return "field strength " + fixed(field, 1) + " uT is outside " + fixed(p.field_min_ut, 1) +
           ".." + fixed(p.field_max_ut, 1) + " uT: a magnet or steel near the fixture?";
  if (p.wmm_field_ut > 0) {
    // The field the sensor measures (the fitted ellipsoid's mean radius), as ahrsd's own check.
    const double measured = number_at(ph, "measured_field_ut");
    if (std::isnan(measured))
      return std::string("the result has no measured field to check against the World Magnetic Model");
    const double off = 100 * (measured - p.wmm_field_ut) / p.wmm_field_ut;
    if (!(std::fabs(off) <= p.wmm_field_tolerance_percent))
      return "measured field " + fixed(measured, 1) + " uT is " + fixed(off, 1) + " % off the World "
             "Magnetic Model's " + fixed(p.wmm_field_ut, 1) + " uT at " + p.wmm_location +
             " (tolerance " + fixed(p.wmm_field_tolerance_percent, 1) +
             " %): a magnet or steel near the fixture, or the profile's place is wrong?";
    if (p.wmm_dip_tolerance_deg > 0) return dip_problem(p, ph);
  }
  return std::nullopt;
}

Problem readback_problem(const ojson& before, const ojson& after) {
  const std::string state = after.value("state", "none");
  if (state != "stored")
    return "after the reset the board applies " +
           std::string(state == "none" ? "no calibration" : "a calibration that is not stored") +
           ": the store did not survive";
  const ojson a = before.value("params", ojson::object()), b = after.value("params", ojson::object());
  for (const char* key : {"genes", "centre", "scale", "gene_mask", "dataset_id", "method", "rms"})
    if (a.value(key, ojson()) != b.value(key, ojson()))
      return std::string("after the reset the calibration read back differs in ") + key +
             " from the one stored";
  return std::nullopt;
}

Problem swing_problem(const Profile& p, const ojson& s) {
  const double rms = number_at(s, "rms"), max = number_at(s, "max");
  if (!s.value("calibrated", true)) return std::string("the swing ran without the calibration applied");
  if (!(rms <= p.swing_rms_max_deg))
    return "compass swing RMS error " + fixed(rms, 2) + " deg is over the limit of " +
           fixed(p.swing_rms_max_deg, 2) + " deg";
  if (!(max <= p.swing_max_deg))
    return "compass swing max error " + fixed(max, 2) + " deg is over the limit of " +
           fixed(p.swing_max_deg, 2) + " deg";
  return std::nullopt;
}

void take_figures(StationResult& r, const ojson& res) {
  if (res.contains("coverage") && res["coverage"].is_number()) r.coverage = res["coverage"].get<double>();
  if (!res.contains("physical")) return;
  const ojson& ph = res["physical"];
  if (ph.contains("hard_iron_ut") && ph["hard_iron_ut"].size() == 3) {
    std::array<double, 3> h{};
    for (size_t i = 0; i < 3; ++i) h[i] = ph["hard_iron_ut"][i].get<double>();
    r.hard_iron_ut = h;
  }
  if (ph.contains("soft_iron") && ph["soft_iron"].size() == 3) {
    std::array<double, 9> w{};
    for (size_t i = 0; i < 3; ++i)
      for (size_t j = 0; j < 3; ++j) w[3 * i + j] = ph["soft_iron"][i][j].get<double>();
    r.soft_iron = w;
  }
  if (ph.contains("field_ut")) r.field_ut = ph["field_ut"].get<double>();
  if (ph.contains("residual_rms_ut")) r.residual_rms_ut = ph["residual_rms_ut"].get<double>();
  if (ph.contains("residual_rms_percent")) r.residual_rms_percent = ph["residual_rms_percent"].get<double>();
}

}  // namespace ahrs::station
