// --watch's stable names: a port listed as /dev/ttyUSBn is named by the udev link
// /dev/ahrs/SERIAL that points at it, and the two names are one board.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "stable_port.hpp"

namespace {

namespace fs = std::filesystem;
using ahrs::ahrsd::same_port;
using ahrs::ahrsd::stable_port_name;

struct FakeDev {
  fs::path root = fs::temp_directory_path() / ("ahrs_stable_" + std::to_string(getpid()));
  FakeDev() {
    fs::create_directories(root / "ahrs");
    std::ofstream(root / "ttyUSB0") << "";
    std::ofstream(root / "ttyUSB1") << "";
    fs::create_symlink("../ttyUSB1", root / "ahrs" / "FT9XK2");  // as udev makes it: relative
  }
  ~FakeDev() { fs::remove_all(root); }
};

TEST(StablePort, ListedPortIsNamedByItsLink) {
  FakeDev d;
  const std::string links = (d.root / "ahrs").string();
  EXPECT_EQ(stable_port_name((d.root / "ttyUSB1").string(), links), (d.root / "ahrs" / "FT9XK2").string());
  EXPECT_EQ(stable_port_name((d.root / "ttyUSB0").string(), links), (d.root / "ttyUSB0").string());
  // No link directory (no udev rule installed): the port's own name.
  EXPECT_EQ(stable_port_name((d.root / "ttyUSB1").string(), (d.root / "none").string()),
            (d.root / "ttyUSB1").string());
}

TEST(StablePort, LinkAndPortAreTheSameBoard) {
  FakeDev d;
  EXPECT_TRUE(same_port((d.root / "ahrs" / "FT9XK2").string(), (d.root / "ttyUSB1").string()));
  EXPECT_FALSE(same_port((d.root / "ahrs" / "FT9XK2").string(), (d.root / "ttyUSB0").string()));
  EXPECT_FALSE(same_port((d.root / "gone").string(), (d.root / "ttyUSB0").string()));
  EXPECT_TRUE(same_port("/dev/gone", "/dev/gone"));  // a name is its own board, present or not
}

}  // namespace
