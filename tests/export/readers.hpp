// Independent readers of the export formats, and the corrections as each autopilot applies
// them (ArduPilot's AP_Compass_Backend::correct_field, PX4's calibration::Magnetometer::Correct),
// written from their conventions, not from the exporter's code.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "ahrs/hostcal/types.hpp"

namespace export_test {

using ahrs::hostcal::Mat3d;
using ahrs::hostcal::Vec3d;

// NAME,VALUE lines ('#' comments; MAVProxy also takes NAME VALUE).
std::map<std::string, double> read_parm(const std::string& text);
// QGroundControl: vehicle id, component id, name, value, type, tab-separated.
std::map<std::string, double> read_qgc(const std::string& text);
// The C header's float literals in order: offset [3], matrix [3][3] row by row.
std::vector<double> read_c_floats(const std::string& text);
// The angle printed in "drops a rotation of X deg"; 0 when it says the form is exact; -1 when
// neither is there.
double printed_rotation_deg(const std::string& text);

// field = M·(COMPASS_SCALE·(raw + OFS)), raw in milligauss; returned in gauss.
Vec3d apply_ardupilot(const std::map<std::string, double>& p, const Vec3d& raw_gauss);
// field = S·(raw - OFF), in gauss.
Vec3d apply_px4(const std::map<std::string, double>& p, const Vec3d& raw_gauss);
// corrected = M·(raw - O), in the data's units.
Vec3d apply_c(const std::vector<double>& f, const Vec3d& raw);

// The rotation R that best maps a onto b (b ≈ R·a), by the SVD (Kabsch).
Mat3d best_rotation(const std::vector<Vec3d>& a, const std::vector<Vec3d>& b);
double rotation_angle_deg(const Mat3d& r);

}  // namespace export_test
