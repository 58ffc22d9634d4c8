// Helpers of the end-to-end tests: temporary folders (tests/common), a calibration run driven to its result,
// the dataset download and the host replay of the board's GA, and the truth comparison.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ahrs/core/ga.hpp"
#include "ahrs/fastga/replay.hpp"
#include "emu_client.hpp"
#include "temp_dir.hpp"

namespace emu_test {

namespace core = ahrs::core;

using test_util::TempDir;

bool same_bits(float a, float b);

// cal_start with the paper's Table 1 (the message defaults) and a smaller run when asked.
proto::CalStart cal_start(uint16_t samples = 4096, uint32_t generations = 7500, uint64_t seed = 1);

// Waits for the run's cal_result event. The board keeps answering meanwhile: every 0.5 s of
// wall time a cal_status request checks that it does. Throws on timeout.
proto::CalResult wait_result(Client& c, uint32_t dataset_id, double timeout_s);

struct Download {
  proto::DatasetInfo info;
  core::Dataset data;
  uint32_t crc = 0;  // computed here over the samples received
};

// dataset_info and every sample in chunks of 20 (ahrs/fastga/download.hpp: each chunk checked,
// the CRC-32C computed over the samples and checked against dataset_info's). Reports failures
// through gtest assertions (check HasFatalFailure after it).
void download(Client& c, Download& d);

// The host replay of the board's run (the project's one, ahrs/fastga/replay.hpp): same code,
// settings, seed and samples.
using Replay = ahrs::fastga::ReplayedRun;
Replay replay(const Download& d);

// RMS angle (degrees) between the true field direction and the board's calibration applied to
// the noise-free distorted field, over 2000 directions covering the sphere.
double direction_error_rms(const nlohmann::json& truth, const proto::CalResult& r);

// The next n complete lines (CR LF stripped) from a pty, skipping the first partial one.
std::vector<std::string> read_lines(const std::string& path, size_t n, double timeout_s);

nlohmann::json read_json(const std::string& path);

}  // namespace emu_test
