// The host side of an on-board calibration: start it, wait for its result, download the exact
// dataset the board used and replay the GA on the host (daemon/fastga, the core's own GA with a
// vectorised evaluator) to compare with the board's result bit for bit.
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "ahrs/core/dataset.hpp"
#include "ahrs/core/ga.hpp"
#include "ahrs/core/refine.hpp"
#include "ahrs/core/vertical.hpp"
#include "ahrs/fastga/replay.hpp"
#include "ahrs/link/blocking_client.hpp"

namespace onboard {

namespace proto = ahrs::protocol;
// The board over its pty: the daemon's link, waited for (ahrs/link/blocking_client.hpp).
using Client = ahrs::link::BlockingClient;

// The link's options for an image under QEMU, which shares the machine with the build and the
// host replay: a reply may come late, so a request gets more time and more attempts than
// PROTOCOL.md section 8's defaults (a resend is safe: the board answers it from its reply cache).
ahrs::link::LinkOptions qemu_link_options(const std::string& pty);

// Every preset's name, in the order --help lists them.
inline constexpr const char* kPresetNames[] = {"paper",   "fast",          "small",       "refined",
                                               "refined+accel", "refined+vert", "paper+accel"};
// "paper, fast, ..." for messages.
std::string preset_list();

// cal_start for a preset: "paper" (Table 1 of the paper: 4096 samples, population 32, subset
// 64, 7500 generations), "fast" / "small" (fewer generations / a smaller population and
// subset, same dataset), "refined" (the default on-device method: the GA with fewer generations,
// then the board's refinement) and "refined+accel" (the same with the accelerometer term,
// λ = 64), "refined+vert" (refined on the reduced model, sent as cal_start_vertical: a board
// that only yaws, whose vertical axis the board fits from the field's known inclination),
// "paper+accel" (the paper's GA alone with the accelerometer term, λ = 64: its noise-weighted
// form).
// generations > 0 overrides the preset's count.
proto::CalStart cal_start_preset(const std::string& name, uint32_t generations = 0);

// The sine of the inclination a preset sends with cal_start_vertical (the image's simulated
// field, physics::EarthField{}), or nothing for a plain cal_start.
std::optional<float> preset_sin_inclination(const std::string& name);

// The GA settings the board runs for a cal_start (the mapping of firmware/app's commands.cpp;
// archive_interval keeps the core's default, as on the board).
ahrs::core::GaSettings ga_settings(const proto::CalStart& m);

// Sends cal_start (cal_start_vertical with sin_inclination), then waits up to timeout_s (wall
// time) for the run's cal_result event.
proto::CalResult calibrate(Client& link, const proto::CalStart& start,
                           std::optional<float> sin_inclination, double timeout_s);

struct Download {
  proto::DatasetInfo info;
  std::unique_ptr<ahrs::core::Dataset> data = std::make_unique<ahrs::core::Dataset>();
  uint32_t crc = 0;  // computed here over the samples received
};

// dataset_info and every sample, 20 per dataset_read (ahrs/fastga/download.hpp: each chunk
// checked, and the CRC-32C against dataset_info's).
Download download(Client& link);

// The host replay (the project's one, ahrs/fastga/replay.hpp): the normalisation the board
// computes (sphere fit, or field_ut), the GA, the refinement when the run's method has one, and
// the vertical fit of a cal_start_vertical run (sin_inclination) on the reduced model.
using Replay = ahrs::fastga::ReplayedRun;
Replay replay(const Download& d, std::optional<float> sin_inclination = std::nullopt);

// Empty when the board's result equals the replay bit for bit (genes, centre, scale, sse, rms,
// mean_abs, gene mask, generations, seed; the GA's genes, the refinement's objective at both ends and its
// trials), else a description of the first difference.
std::string compare(const proto::CalResult& board, const Replay& host);

}  // namespace onboard
