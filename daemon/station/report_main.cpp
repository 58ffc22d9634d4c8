// ahrs-station-report BATCH-DIR [OUT-DIR]: the batch report (report.hpp), by default into
// BATCH-DIR/report. Exit 0 written, 2 when the batch folder cannot be read, 1 otherwise.
#include <cstdio>
#include <string>

#include "ahrs/station/report.hpp"

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3 || std::string(argv[1]) == "--help") {
    std::fprintf(stderr, "usage: ahrs-station-report BATCH-DIR [OUT-DIR]\n");
    return 2;
  }
  const std::string batch = argv[1];
  const std::string out = argc == 3 ? argv[2] : batch + "/report";
  try {
    ahrs::station::write_report(batch, out);
    return 0;
  } catch (const ahrs::station::ReportError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return e.exit_code();
  }
}
