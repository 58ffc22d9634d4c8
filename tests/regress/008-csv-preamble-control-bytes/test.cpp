// Found by the csv fuzzer: a units preamble line ("# gyro: ...", "# mag: ...") whose unit holds
// control bytes was quoted as it was, so the error message carried them to the terminal. The
// preamble's messages now quote a unit as every other field is quoted (\xHH, at most 40 shown).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "ahrs/error.hpp"
#include "ahrs/hostcal/csv.hpp"

namespace {

std::string message_of(const char* file) {
  std::ifstream f(std::string(REGRESS_DIR) + "/" + file, std::ios::binary);
  std::stringstream bytes;
  bytes << f.rdbuf();
  std::istringstream in(bytes.str());
  try {
    (void)ahrs::hostcal::parse_csv(in, file);
  } catch (const ahrs::Error& e) {
    return e.what();
  }
  return "";
}

TEST(Regress008, APreambleUnitWithControlBytesIsQuotedPrintably) {
  for (const char* file : {"gyro_unit.csv", "mag_unit.csv"}) {
    const std::string m = message_of(file);
    ASSERT_FALSE(m.empty()) << file << " was accepted";
    EXPECT_NE(m.find("preamble: "), std::string::npos) << m;
    EXPECT_NE(m.find("\\x"), std::string::npos) << m;  // the bytes, shown as \xHH
    for (char c : m) EXPECT_GE(static_cast<unsigned char>(c), 0x20) << file << ": " << m;
  }
}

}  // namespace
