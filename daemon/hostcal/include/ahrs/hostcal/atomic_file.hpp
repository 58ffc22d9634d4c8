// Output files appear whole or not at all: the content goes to a temporary file beside the
// target, is flushed to disk and then renamed over it, so a reader (or a crash) never sees a
// partial file.
#pragma once
#include <string>
#include <string_view>

namespace ahrs::hostcal {

// Throws UserError "path: cannot write: reason" and leaves no temporary file behind on failure.
void write_file_atomic(const std::string& path, std::string_view content);

}  // namespace ahrs::hostcal
