// Files a command writes where the user asks (--out): written here, by ahrsctl, with the user's
// own rights. The daemon writes only inside its data directory; it hands the content back.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "client.hpp"

namespace ahrs::ahrsctl {

// Before the command runs: dir (or its nearest existing parent) must be a directory the user
// can write in. Throws ahrs::Error (usage) "OPTION DIR: reason".
void check_out_dir(const std::string& dir, const std::string& option);

// Creates dir and writes each (name, content) into it atomically (a temporary file renamed).
// Returns the paths written. Throws ahrs::Error (io) naming the file.
ojson write_out_files(const std::string& dir,
                      const std::vector<std::pair<std::string, std::string>>& files);

}  // namespace ahrs::ahrsctl
