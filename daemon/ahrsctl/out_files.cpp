#include "out_files.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace ahrs::ahrsctl {

namespace fs = std::filesystem;

void check_out_dir(const std::string& dir, const std::string& option) {
  fs::path p = fs::absolute(dir).lexically_normal();
  std::error_code ec;
  while (!fs::exists(p, ec) && p.has_parent_path() && p != p.parent_path()) p = p.parent_path();
  if (!fs::is_directory(p, ec))
    throw Error(Fault::usage, option + " " + dir + ": " + p.string() + " is not a directory");
  if (::access(p.c_str(), W_OK | X_OK) != 0)
    throw Error(Fault::usage, option + " " + dir + ": cannot write in " + p.string() + ": " +
                                  std::strerror(errno));
}

ojson write_out_files(const std::string& dir,
                      const std::vector<std::pair<std::string, std::string>>& files) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw Error(Fault::io,
                dir + ": cannot create the directory" + (ec ? ": " + ec.message() : std::string()));
  ojson written = ojson::array();
  for (const auto& [name, content] : files) {
    const fs::path path = (fs::path(dir) / name).lexically_normal();
    const fs::path tmp = path.string() + ".tmp";
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      out << content;
      out.flush();
      if (!out) {
        fs::remove(tmp, ec);
        throw Error(Fault::io, path.string() + ": cannot write: " + std::strerror(errno));
      }
    }
    fs::rename(tmp, path, ec);
    if (ec) {
      const std::string why = ec.message();
      fs::remove(tmp, ec);
      throw Error(Fault::io, path.string() + ": cannot write: " + why);
    }
    written.push_back(path.string());
  }
  return written;
}

}  // namespace ahrs::ahrsctl
