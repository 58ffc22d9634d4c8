// Magnetometer recordings in CSV.
//
// Format: the header is the first line naming a recognised column (mx, my, mz, ax, ay, az, gx,
// gy, gz, t_s; any order, case-insensitive, spaces and double quotes around names ignored);
// every line before it is skipped (such as the "Fs,50.00" preamble of a QMC5883L logger). The
// header must name mx, my and mz; ax/ay/az and gx/gy/gz are read when all three of a group are
// present, t_s when present; other columns are ignored. Fields are separated by commas; blank
// lines are skipped; every other line after the header is a sample and must hold a finite
// number in every recognised column.
//
// Units and scales (the preamble): lines before the header that start with '#' are comments,
// except those that declare a sensor group's unit, which every CSV ahrsbench writes carries:
//   # mag: counts of 0.0833333358 uT      values are counts; one count is that much of the unit
//   # acc: g (counts of 0.000244140625 g)  values are in the unit; the sensor's count for exact
//                                         requantisation
//   # mag: uT                             values are in the unit
//   # acc: none                           the group's columns hold no reading: not read
// (groups mag, acc, gyro). Values in counts are converted to the unit as they are read, so the
// Recording is in physical units; the accelerometer's unit must be g. A declared count scale
// makes to_dataset take exactly the sensor's counts (dataset.hpp).
//
// Every problem throws ahrs::Error naming the source, the line and the problem, e.g.
//   "run.csv:7: field my: 'abc' is not a number"
//   "run.csv:2-9: only 8 usable samples; at least 9 are needed"
// including: cannot open, empty file, no header, missing column, missing field, non-numeric or
// non-finite value, fewer than 9 samples, all samples (nearly) identical.
#pragma once
#include <cstdint>
#include <istream>
#include <string>
#include <vector>

#include "ahrs/hostcal/types.hpp"

namespace ahrs::hostcal {

// Nine unknowns need at least nine equations.
inline constexpr std::size_t kMinSamples = 9;

struct Recording {
  std::string source;         // the file name as given; "<stdin>" for "-"
  uint32_t header_line = 0;   // 1-based
  std::vector<Vec3d> mag;     // input units, as read
  std::vector<uint32_t> line; // source line of each sample
  bool has_acc = false;
  bool has_gyro = false;
  bool has_time = false;
  // Declared by the preamble (empty / 0 when not): each group's unit, and its count in that unit.
  std::string mag_unit, acc_unit, gyro_unit;
  double mag_count = 0.0, acc_count = 0.0, gyro_count = 0.0;
  std::vector<Vec3d> acc;     // filled when has_acc
  std::vector<Vec3d> gyro;    // filled when has_gyro
  std::vector<double> t_s;    // filled when has_time
};

// Reads a file, or standard input for "-".
Recording read_csv(const std::string& path);

// Parses a stream; source names it in messages.
Recording parse_csv(std::istream& in, const std::string& source);

// "source:first-last", the sample lines, for messages about the data as a whole.
std::string sample_lines(const Recording& r);

}  // namespace ahrs::hostcal
