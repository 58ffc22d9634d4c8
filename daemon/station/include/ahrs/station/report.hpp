// The batch report: OUT-DIR/report.html, report.csv and img/*.png (yield, distributions over
// the batch, per board the raw and corrected field cloud and the swing's deviation curve),
// drawn from a batch folder (daemon/station/README.md, "Batch folder") by the station's report
// script, station_report.py, with matplotlib.
#pragma once
#include <string>

#include "ahrs/error.hpp"

namespace ahrs::station {

// The script: $AHRS_STATION_REPORT_SCRIPT, else the installed one beside the program
// (BIN/../share/ahrsbench/station_report.py), else the source tree's.
std::string report_script();

// Writes the report with $AHRS_PYTHON, else /usr/bin/python3 (Debian's, with
// python3-matplotlib), else python3; the script's summary line goes to stdout. A report that could
// not be written throws ahrs::Error with the script's own message (it names the file): Fault::input
// for a batch folder that cannot be read, Fault::failed when the script failed, Fault::io when it
// could not be started.
void write_report(const std::string& batch_dir, const std::string& out_dir);

}  // namespace ahrs::station
