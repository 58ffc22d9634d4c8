// The daemon's error codes (ahrs/control_codes.hpp) and ahrsctl's exit codes (its client's
// exit_code_of) against daemon/CONTROL.md, which is normative: the code has one table of each,
// the document the other, and they must say the same.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "ahrs/control_codes.hpp"
#include "client.hpp"

namespace {

using ahrs::Error;
using ahrs::Fault;
namespace control = ahrs::control;

constexpr Fault kFaults[] = {Fault::usage,  Fault::input,       Fault::refused,
                             Fault::failed, Fault::link,        Fault::store,
                             Fault::io,     Fault::interrupted, Fault::internal};
static_assert(std::size(kFaults) == ahrs::kFaultCount);

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(' ');
  const size_t b = s.find_last_not_of(' ');
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

// The cells of each row of the CONTROL.md table whose header row is `header`.
std::vector<std::vector<std::string>> table(const std::string& header) {
  std::ifstream in(AHRS_SOURCE_DIR "/daemon/CONTROL.md");
  EXPECT_TRUE(in) << "daemon/CONTROL.md";
  std::vector<std::vector<std::string>> rows;
  std::string line;
  bool inside = false;
  while (std::getline(in, line)) {
    if (!inside) {
      inside = line == header;
      continue;
    }
    if (line.rfind('|', 0) != 0) break;
    if (line.rfind("|---", 0) == 0) continue;
    std::vector<std::string> cells;
    for (size_t a = 1, b; (b = line.find('|', a)) != std::string::npos; a = b + 1)
      cells.push_back(trim(line.substr(a, b - a)));
    rows.push_back(cells);
  }
  EXPECT_FALSE(rows.empty()) << "no table '" << header << "' in daemon/CONTROL.md";
  return rows;
}

// The `code`s of a cell.
std::vector<std::string> codes_in(const std::string& cell) {
  std::vector<std::string> out;
  for (size_t a = cell.find('`'); a != std::string::npos; a = cell.find('`', a + 1)) {
    const size_t b = cell.find('`', a + 1);
    if (b == std::string::npos) break;
    out.push_back(cell.substr(a + 1, b - a - 1));
    a = b;
  }
  return out;
}

TEST(ControlCodes, TheDocumentListsEveryCodeOfTheTableAndNoOther) {
  std::set<std::string> documented, coded;
  for (const auto& row : table("| Code | Meaning |")) {
    ASSERT_EQ(codes_in(row.at(0)).size(), 1u) << row.at(0);
    documented.insert(codes_in(row[0])[0]);
  }
  for (const control::Code& c : control::kCodes)
    EXPECT_TRUE(coded.insert(std::string(c.name)).second) << c.name;
  EXPECT_EQ(documented, coded);
}

TEST(ControlCodes, AnErrorOfAnUnknownCodeIsABug) {
  const Error e = control::error("no_such_code", "board X: something");
  EXPECT_EQ(e.fault(), Fault::internal);
  EXPECT_EQ(e.code(), "internal");
  const Error busy = control::error("board_busy", "board X: busy");
  EXPECT_EQ(busy.fault(), Fault::refused);
  EXPECT_EQ(busy.code(), "board_busy");
}

TEST(ControlCodes, EveryFaultRepliesWithACodeOfTheTable) {
  for (Fault f : kFaults)
    EXPECT_TRUE(control::fault_of(control::code_of(f)).has_value()) << ahrs::fault_name(f);
}

TEST(AhrsctlExitCodes, EveryCodeTheDocumentListsExitsAsItSays) {
  std::map<std::string, int> documented;
  for (const auto& row : table("| Exit | Meaning | Error codes |"))
    for (const std::string& code : codes_in(row.at(2))) documented[code] = std::stoi(row[0]);
  ASSERT_GE(documented.size(), 10u);
  for (const auto& [code, exit] : documented) {
    EXPECT_EQ(ahrs::ahrsctl::exit_code_of(code), exit) << code;
    // As the client raises a reply's error: the code's fault, the code kept.
    const Error e(control::fault_of(code).value_or(Fault::failed), "m", code);
    EXPECT_EQ(ahrs::ahrsctl::exit_code_of(e), exit) << code;
  }
}

TEST(AhrsctlExitCodes, AnErrorWithoutACodeExitsAsTheCodeItIsReportedWith) {
  for (Fault f : kFaults) {
    const Error e(f, "m");
    const std::string code = ahrs::ahrsctl::code_of(e);
    EXPECT_EQ(ahrs::ahrsctl::exit_code_of(e), ahrs::ahrsctl::exit_code_of(code))
        << ahrs::fault_name(f) << " reported as " << code;
  }
  EXPECT_EQ(ahrs::ahrsctl::exit_code_of(Error(Fault::usage, "m")), ahrs::ahrsctl::kExitUsage);
  EXPECT_EQ(ahrs::ahrsctl::exit_code_of(Error(Fault::link, "m")), ahrs::ahrsctl::kExitNoDaemon);
  EXPECT_EQ(ahrs::ahrsctl::exit_code_of(Error(Fault::interrupted, "m")),
            ahrs::ahrsctl::kExitInterrupted);
}

}  // namespace
