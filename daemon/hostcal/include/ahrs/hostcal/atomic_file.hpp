// Output files appear whole or not at all: the content goes to a temporary file beside the
// target, is flushed to disk and then renamed over it, so a reader (or a crash) never sees a
// partial file.
#pragma once
#include <optional>
#include <string>
#include <string_view>

namespace ahrs::hostcal {

// Throws ahrs::Error "path: cannot write: reason" and leaves no temporary file behind on failure.
void write_file_atomic(const std::string& path, std::string_view content);

// The temporary a writer with process id `pid` writes `path` to first: PATH.tmp.PID, beside the
// target (rename() is atomic only within one file system) and one per process (two writers of
// the same file never share one). Anything that writes a file whole uses this name, so that
// whoever cleans up after a killed writer (a spool, say) can tell its temporaries.
std::string temporary_of(const std::string& path, long pid);

// What a file name left by a writer is: its target's name and the writer's pid, or nullopt for
// a name that is no such temporary.
struct Temporary {
  std::string target;
  long pid = 0;
};
std::optional<Temporary> parse_temporary(std::string_view name);

}  // namespace ahrs::hostcal
