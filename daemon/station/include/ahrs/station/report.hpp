// The batch report: OUT-DIR/report.html, report.csv and img/*.png (yield, distributions over
// the batch, per board the raw and corrected field cloud and the swing's deviation curve),
// drawn from a batch folder (daemon/station/README.md, "Batch folder") by the station's report
// script, station_report.py, with matplotlib.
#pragma once
#include <stdexcept>
#include <string>

namespace ahrs::station {

// A report that could not be written: the script's own message (it names the file), and the
// exit code for it: 2 a batch folder that cannot be read, 1 anything else.
class ReportError : public std::runtime_error {
 public:
  explicit ReportError(const std::string& what, int exit_code = 1)
      : std::runtime_error(what), exit_code_(exit_code) {}
  int exit_code() const { return exit_code_; }

 private:
  int exit_code_;
};

// The script: $AHRS_STATION_REPORT_SCRIPT, else the installed one beside the program
// (BIN/../share/ahrsbench/station_report.py), else the source tree's.
std::string report_script();

// Writes the report with $AHRS_PYTHON, else /usr/bin/python3 (Debian's, with
// python3-matplotlib), else python3; the script's summary line goes to stdout. Throws ReportError.
void write_report(const std::string& batch_dir, const std::string& out_dir);

}  // namespace ahrs::station
