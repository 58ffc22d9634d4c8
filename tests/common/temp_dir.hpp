// The tests' temporary directories, one implementation for every suite.
#pragma once
#include <filesystem>
#include <string>

namespace test_util {

// A fresh directory under /tmp (short: Unix socket paths have a 108-byte limit), named after
// `tag`, removed at the end unless the test failed (then kept, and its path printed, for
// inspection).
class TempDir {
 public:
  explicit TempDir(const std::string& tag);
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace test_util
