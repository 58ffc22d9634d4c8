// The on-device calibration run: collect a dataset from the live sensor while the board is
// turned, normalise it (sphere fit), run the GA cooperatively in bounded slices, finish.
//
// Nothing here blocks or waits: the App calls add_sample() from its sampling loop while
// collecting and work() once per poll() while fitting; each work() call does one bounded piece
// (the sphere fit, one GA slice, or the final whole-dataset evaluation), so the board answers
// ping and cancel between pieces. A GA slice is at most kSliceResiduals residual evaluations
// (paper preset: 8 generations of 32 × 64 ≈ 5 ms on a 100 MHz Cortex-M4F), and never crosses the
// next 1 % of the generations, so progress can be reported exactly at every 1 %.
#pragma once
#include <cstdint>

#include "ahrs/app/calibration.hpp"
#include "ahrs/app/hal.hpp"
#include "ahrs/core/dataset.hpp"
#include "ahrs/core/ga.hpp"
#include "ahrs/core/status.hpp"

namespace ahrs::app {

inline constexpr uint32_t kSliceResiduals = 16384;
inline constexpr uint64_t kProgressIntervalUs = 250000;  // report at least every 250 ms
inline constexpr uint32_t kCoverageCells = 32;           // 4 bands of equal area × 8 sectors

enum class CalPhase : uint8_t {
  idle = 0,
  collecting = 1,
  normalising = 2,
  running = 3,    // GA generations
  finishing = 4,  // whole-dataset evaluation and checks
  done = 5,
  failed = 6,
  cancelled = 7,
};

struct CalJobSettings {
  ahrs::core::GaSettings ga{};
  uint32_t sample_count = ahrs::core::kDatasetCapacity;
};

struct CalProgress {
  CalPhase phase;
  uint32_t samples;      // collected so far
  uint32_t sample_count; // of this many
  float coverage;        // 0..1, share of the coverage cells hit (live indicator, see cal_job.cpp)
  uint32_t generation;
  uint32_t generations;
  float best_fitness;
  float step;            // mutation step h_i
};

// What finished runs report; valid when phase() == done (and, with status, when failed).
struct CalOutcome {
  ahrs::core::Status status = ahrs::core::Status::ok;
  ahrs::core::GaResult result{};
  uint64_t elapsed_us = 0;  // device time of the GA phase only (GaRun start to finish)
  uint32_t dataset_id = 0;
  uint32_t dataset_crc = 0;
};

// CRC-32C over the dataset's samples as little-endian int16: mx my mz ax ay az, 12 bytes each.
uint32_t dataset_crc32c(const ahrs::core::Dataset& d);

// Serialised sample (12 bytes, little-endian), the form of the CRC and of dataset download.
void sample_encode(const ahrs::core::RawSample& s, uint8_t out[12]);

class CalJob {
 public:
  // Starts collecting. Any previous dataset is dropped. invalid_settings / capacity_exceeded /
  // too_few_samples when the settings cannot work (checked before anything is collected).
  [[nodiscard]] ahrs::core::Status start(const CalJobSettings& s, const SensorInfo& info,
                                         uint32_t dataset_id);

  // Collecting: stores one reading. Returns true when this sample completed the dataset.
  bool add_sample(const SensorReading& r);

  // Fitting: does one bounded piece of work at device time now_us. Returns true while more
  // fitting work remains (the caller must not sleep).
  bool work(uint64_t now_us);

  void cancel();
  bool active() const { return phase_ >= CalPhase::collecting && phase_ <= CalPhase::finishing; }
  bool collecting() const { return phase_ == CalPhase::collecting; }
  CalPhase phase() const { return phase_; }
  CalProgress progress() const;

  // True when a progress report is due at now_us (every 250 ms, every 1 % of the generations or
  // samples, and on every phase change); mark_reported() restarts both counters.
  bool progress_due(uint64_t now_us) const;
  void mark_reported(uint64_t now_us);

  const CalOutcome& outcome() const { return outcome_; }
  // Lets a caller alter the result before it is reported (the emulator's wrong-result fault).
  ahrs::core::GaResult& mutable_result() { return outcome_.result; }

  // The dataset of the last run and its settings, complete once collection ended.
  bool dataset_ready() const { return dataset_ready_; }
  const ahrs::core::Dataset& dataset() const { return data_; }
  const CalJobSettings& settings() const { return settings_; }
  uint32_t dataset_id() const { return outcome_.dataset_id; }
  uint32_t dataset_crc() const { return outcome_.dataset_crc; }

 private:
  void set_phase(CalPhase p) { phase_ = p; phase_changed_ = true; }
  void fail(ahrs::core::Status s);
  void cover();
  uint32_t slice_generations() const;

  CalPhase phase_ = CalPhase::idle;
  bool phase_changed_ = false;
  bool dataset_ready_ = false;
  CalJobSettings settings_{};
  ahrs::core::Dataset data_{};  // the one dataset buffer: 4096 × 12 B = 48 KB
  ahrs::core::Normalisation norm_{};
  ahrs::core::GaRun ga_{};      // population, subset features, forms: about 17 KB
  CalOutcome outcome_{};
  uint64_t ga_start_us_ = 0;
  uint64_t reported_us_ = 0;
  uint32_t reported_generation_ = 0;
  uint32_t reported_samples_ = 0;
  // Live coverage: running min/max of the counts give a provisional centre.
  int16_t lo_[3]{};
  int16_t hi_[3]{};
  uint32_t cells_ = 0;  // bitmap of coverage cells hit, kCoverageCells bits
};

}  // namespace ahrs::app
