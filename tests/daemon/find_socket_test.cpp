// Tried as a new user would after installing the package: `ahrsctl boards` said "no daemon at
// /run/user/1000/ahrsd.sock" while the system service listened on /run/ahrsd/ahrsd.sock, until
// AHRSD_SOCKET was exported. ahrsctl now takes the service's socket when its personal default
// has none, and only then: an explicit choice ($AHRSD_SOCKET, --data-dir) is never overridden.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "client.hpp"

namespace {

namespace fs = std::filesystem;
using ahrs::ahrsctl::find_socket;

// A listening Unix socket at path for the test's lifetime (a daemon, as far as a path goes).
class Listener {
 public:
  explicit Listener(const std::string& path) {
    fd_ = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strncpy(a.sun_path, path.c_str(), sizeof a.sun_path - 1);
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0) << path;
    EXPECT_EQ(::listen(fd_, 1), 0);
  }
  ~Listener() { ::close(fd_); }
  Listener(const Listener&) = delete;
  Listener& operator=(const Listener&) = delete;

 private:
  int fd_ = -1;
};

class FindSocket : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("find_socket_" + std::to_string(getpid()));
    fs::create_directories(dir_ / "run");
    for (const char* v : {"XDG_RUNTIME_DIR", "AHRSD_SOCKET", "XDG_DATA_HOME", "HOME"}) {
      if (const char* s = std::getenv(v)) saved_.emplace_back(v, s);
      ::unsetenv(v);
    }
    ::setenv("XDG_RUNTIME_DIR", (dir_ / "run").c_str(), 1);
    personal_ = (dir_ / "run" / "ahrsd.sock").string();
    system_ = (dir_ / "system.sock").string();
  }
  void TearDown() override {
    for (const char* v : {"XDG_RUNTIME_DIR", "AHRSD_SOCKET"}) ::unsetenv(v);
    for (const auto& [k, v] : saved_) ::setenv(k.c_str(), v.c_str(), 1);
    fs::remove_all(dir_);
  }
  fs::path dir_;
  std::string personal_, system_;
  std::vector<std::pair<std::string, std::string>> saved_;
};

TEST_F(FindSocket, TheServicesSocketWhenThePersonalDefaultHasNone) {
  EXPECT_EQ(find_socket({}, system_), personal_) << "no daemon anywhere: the personal default";
  Listener service(system_);
  EXPECT_EQ(find_socket({}, system_), system_);
  Listener mine(personal_);
  EXPECT_EQ(find_socket({}, system_), personal_) << "a daemon of one's own comes first";
}

TEST_F(FindSocket, AnExplicitChoiceIsNeverOverridden) {
  Listener service(system_);
  ::setenv("AHRSD_SOCKET", (dir_ / "elsewhere.sock").c_str(), 1);
  EXPECT_EQ(find_socket({}, system_), (dir_ / "elsewhere.sock").string());
  ::unsetenv("AHRSD_SOCKET");
  // --data-dir names a daemon: with XDG_RUNTIME_DIR set it listens there, as ahrsd chooses.
  EXPECT_EQ(find_socket((dir_ / "data").string(), system_), personal_);
  ::unsetenv("XDG_RUNTIME_DIR");
  EXPECT_EQ(find_socket((dir_ / "data").string(), system_), (dir_ / "data" / "ahrsd.sock").string());
}

TEST_F(FindSocket, AFileThatIsNotASocketIsNoDaemon) {
  std::ofstream(system_) << "not a socket";
  EXPECT_EQ(find_socket({}, system_), personal_);
}

}  // namespace
