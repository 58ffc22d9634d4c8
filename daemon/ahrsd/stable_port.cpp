#include "stable_port.hpp"

#include <algorithm>
#include <filesystem>
#include <vector>

namespace ahrs::ahrsd {

namespace fs = std::filesystem;

bool same_port(const std::string& a, const std::string& b) {
  if (a == b) return true;
  std::error_code ec;
  const bool same = fs::equivalent(a, b, ec);
  return !ec && same;
}

std::string stable_port_name(const std::string& port, const std::string& dir) {
  std::error_code ec;
  std::vector<std::string> links;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec))
    links.push_back(e.path().string());
  std::sort(links.begin(), links.end());  // the same answer whatever the directory order
  for (const std::string& l : links)
    if (same_port(l, port)) return l;
  return port;
}

}  // namespace ahrs::ahrsd
