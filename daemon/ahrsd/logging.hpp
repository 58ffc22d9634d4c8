// ahrsd's log: spdlog to the console (stderr) and to a rotating file (5 MB × 3). SIGHUP calls
// reopen_log(), so a log rotated away by logrotate is let go and a new file started.
#pragma once
#include <string>

namespace ahrs::ahrsd {

// Throws ahrs::Error (io) "log FILE: reason" when the file cannot be opened.
void start_log(const std::string& file, const std::string& level);
void reopen_log();

}  // namespace ahrs::ahrsd
