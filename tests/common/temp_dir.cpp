#include "temp_dir.hpp"

#include <stdlib.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <exception>
#include <stdexcept>
#include <system_error>

namespace test_util {

TempDir::TempDir(const std::string& tag) {
  std::string tmpl = "/tmp/ahrs-" + tag + "-XXXXXX";
  if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp " + tmpl + " failed");
  path_ = tmpl;
}

TempDir::~TempDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  if (std::uncaught_exceptions() > 0 || (info != nullptr && info->result()->Failed())) {
    std::fprintf(stderr, "kept %s for inspection\n", path_.c_str());
    return;
  }
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

}  // namespace test_util
