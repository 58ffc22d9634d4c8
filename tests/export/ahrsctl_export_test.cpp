// ahrsctl calibration --format: the daemon's `calibration` reply (input_units in µT) written as
// each format, the same text the library renders; refusals name the reason.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "ahrs/export/export.hpp"
#include "cmd_export.hpp"
#include "readers.hpp"

namespace {

using ahrs::ahrsctl::ExportOptions;
using ahrs::ahrsctl::ojson;
namespace fs = std::filesystem;

// A reply as ahrsd's cmd_calibration builds it (daemon/CONTROL.md, `calibration`).
ojson reply(int gene_mask) {
  return ojson{{"state", "stored"},
               {"active_slot", 0},
               {"params", {{"source", "on_device_ga"}, {"gene_mask", gene_mask}, {"dataset_id", 7}}},
               {"slots", ojson::array()},
               {"input_units",
                {{"unit", "uT"},
                 {"bias", {0.31, -0.22, 0.45}},
                 {"K", {{0.978, 0.0, 0.0}, {-0.0024, 0.9814, 0.0}, {0.0016, -0.003, 0.9792}}}}},
               {"board", "EMU0001"}};
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(AhrsctlExport, WritesTheLibrarysFormatFromTheReply) {
  const fs::path out = fs::temp_directory_path() / ("ahrsctl_export_" + std::to_string(getpid()));
  const ojson r = reply(511);
  ahrs::exportcal::Calibration cal =
      ahrs::exportcal::calibration_from_json(nlohmann::json::parse(r["input_units"].dump()));
  cal.gauss_per_unit = 0.01;
  for (const char* f : {"ardupilot", "px4", "c"}) {
    ExportOptions o{f, out.string()};
    testing::internal::CaptureStderr();
    ASSERT_TRUE(ahrs::ahrsctl::write_export(o, r));
    const std::string err = testing::internal::GetCapturedStderr();
    const std::string text = slurp(out);
    if (std::string(f) == "ardupilot") {
      const auto mine = export_test::read_parm(text);
      const auto lib = export_test::read_parm(render(ahrs::exportcal::Format::ardupilot, cal));
      EXPECT_EQ(mine, lib);
      EXPECT_NE(err.find("drops a rotation of"), std::string::npos) << err;
      EXPECT_NE(text.find("Board EMU0001"), std::string::npos);
    } else if (std::string(f) == "px4") {
      EXPECT_EQ(export_test::read_qgc(text),
                export_test::read_qgc(render(ahrs::exportcal::Format::px4, cal)));
    } else {
      EXPECT_EQ(export_test::read_c_floats(text),
                export_test::read_c_floats(render(ahrs::exportcal::Format::c, cal)));
    }
  }
  fs::remove(out);
  EXPECT_FALSE(ahrs::ahrsctl::write_export(ExportOptions{}, r));  // no --format: today's text
}

TEST(AhrsctlExport, ReducedModelAndNoCalibrationAreRefused) {
  try {
    ahrs::ahrsctl::write_export(ExportOptions{"px4", "/nonexistent/x"}, reply(0x1b));
    FAIL() << "exported the reduced model";
  } catch (const ahrs::Error& e) {
    EXPECT_NE(std::string(e.what()).find("reduced model"), std::string::npos) << e.what();
  }
  ojson none{{"state", "none"}, {"board", "EMU0001"}, {"params", ojson::object()}};
  try {
    ahrs::ahrsctl::write_export(ExportOptions{"ardupilot", ""}, none);
    FAIL() << "exported no calibration";
  } catch (const ahrs::Error& e) {
    EXPECT_NE(std::string(e.what()).find("EMU0001 has no calibration"), std::string::npos);
  }
}

}  // namespace
