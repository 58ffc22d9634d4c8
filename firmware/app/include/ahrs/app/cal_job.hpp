// The on-device calibration run: collect a dataset from the live sensor while the board is
// turned, normalise it (sphere fit, or a given field strength), run the GA cooperatively in
// bounded slices, finish.
//
// Nothing here blocks or waits: the App calls add_sample() from its sampling loop while
// collecting and work() once per poll(); each work() call does one bounded piece (the
// normalisation, one GA slice, the final whole-dataset evaluation, or one slice of the
// refinement), so the board answers ping and cancel between pieces. A GA slice is at most kSliceResiduals residual evaluations (paper
// preset: 8 generations of 32 × 64, a few ms on a 100 MHz Cortex-M4F), and never crosses the
// next 1 % of the generations, so progress can be reported exactly at every 1 %.
#pragma once
#include <cstdint>

#include "ahrs/app/coverage.hpp"
#include "ahrs/hal/hal.hpp"
#include "ahrs/core/dataset.hpp"
#include "ahrs/core/ga.hpp"
#include "ahrs/core/refine.hpp"
#include "ahrs/core/vertical.hpp"
#include "ahrs/core/status.hpp"

namespace ahrs::app {

inline constexpr uint32_t kSliceResiduals = 16384;
// PROTOCOL.md promises a cal_progress at least every 250 ms of device time. The board checks
// once per main-loop turn, so a report can be one turn late: it reports 200 ms after the last
// one, which keeps the promise while a turn takes at most kMaxTurnUs of device time. A GA slice
// is a few ms on the Cortex-M4F, the emulator caps its turns at kMaxTurnUs, and the longer
// single pieces (normalisation, the final evaluation) each begin and end with a phase change,
// which is reported at once.
inline constexpr uint64_t kProgressPromiseUs = 250000;
inline constexpr uint64_t kMaxTurnUs = 50000;
inline constexpr uint64_t kProgressIntervalUs = kProgressPromiseUs - kMaxTurnUs;
// A refinement slice: this many sample visits (a quarter of a 4096-sample pass; a visit costs
// about ten residuals with the accelerometer term, so a slice is of the order of a GA slice).
inline constexpr uint32_t kRefineSliceSamples = 1024;

enum class CalPhase : uint8_t {
  idle = 0,
  collecting = 1,
  normalising = 2,
  running = 3,    // GA generations
  finishing = 4,  // whole-dataset evaluation and checks
  refining = 5,   // the refinement of the GA's result (CalJobSettings::refine_iterations)
  vertical = 6,   // the vertical axis from the dip (CalJobSettings::vertical)
  done = 7,       // the fit finished (its result still has to pass the quality gate)
  failed = 8,     // see CalOutcome: collection timed out or the fit could not run
  cancelled = 9,
};

struct CalJobSettings {
  ahrs::core::GaSettings ga{};
  uint32_t sample_count = ahrs::core::kDatasetCapacity;
  uint32_t sample_divider = 1;     // keep one sensor sample in this many
  uint64_t collect_timeout_us = 0; // 0: no timeout
  float field_counts = 0.0f;       // > 0: normalise by this field strength instead of a sphere fit
  float coverage_target = 0.0f;    // (0, 1]: stop collecting once covered; 0: by size only
  float min_angle_deg = 0.0f;      // (0, 60]: keep a sample only this far from the kept ones
  // Genes to fit; 0: the model the dataset's coverage determines, chosen after normalisation
  // (run_settings.hpp). ga.gene_mask is set from it.
  uint16_t gene_mask = ahrs::core::kAllGenes;
  // > 0: after the GA, refine its result (core/refine.hpp) in at most this many trials; 0: the
  // GA alone (the paper's method).
  uint32_t refine_iterations = 0;
  // A vehicle that can only yaw (cal_start_vertical): when the run's model is the reduced one,
  // the vertical axis is fitted from the dip at this inclination after the GA and refinement.
  bool vertical = false;
  float sin_inclination = 0.0f;
};

struct CalProgress {
  CalPhase phase;
  uint32_t samples;       // collected so far
  uint32_t sample_count;  // of this many
  float coverage;         // 0..1, share of the coverage cells hit (coverage.hpp)
  uint32_t generation;
  uint32_t generations;
  float best_fitness;
  float step;             // mutation step h_i
  uint64_t elapsed_us;    // device time since start()
};

struct CalOutcome {
  // Status of the fit: ok, a check_solution code from GaRun::finish, or why it could not run
  // (degenerate_data from the normalisation, invalid_settings, ...).
  ahrs::core::Status status = ahrs::core::Status::ok;
  bool timed_out = false;          // failed: collection did not complete in time
  ahrs::core::GaResult result{};   // phase done: the refined result when refined
  ahrs::core::Genes ga_genes{};    // the GA's genes (= result.genes without refinement)
  ahrs::core::RefineResult refine{};  // the refinement (iterations 0 when none ran)
  ahrs::core::VerticalResult vertical{};  // the vertical fit (passes 0 when none ran)
  ahrs::core::GaResult horizontal{};      // with the vertical fit: the result before it
  uint16_t gene_mask = ahrs::core::kAllGenes;  // genes fitted (phase running and after)
  uint64_t elapsed_us = 0;  // device time of the fit only (GaRun start to the last step's end)
};

class CalJob {
 public:
  // Starts collecting at device time now_us. Any previous dataset is dropped.
  // invalid_settings / capacity_exceeded / too_few_samples when the settings cannot work
  // (checked before anything is touched).
  [[nodiscard]] ahrs::core::Status start(const CalJobSettings& s, const SensorInfo& info,
                                         uint32_t dataset_id, uint64_t now_us);

  // Collecting: offers one sensor reading (the divider decides whether it is kept). Returns
  // true when this sample completed the dataset.
  bool add_sample(const SensorReading& r);

  // Does one bounded piece of work at device time now_us (collect timeout and coverage
  // judgement, normalisation, a GA slice, the finish). Returns true while fitting work remains (the caller must not sleep).
  bool work(uint64_t now_us);

  void cancel();
  bool active() const { return phase_ >= CalPhase::collecting && phase_ <= CalPhase::vertical; }
  bool collecting() const { return phase_ == CalPhase::collecting; }
  bool fitting() const { return phase_ >= CalPhase::normalising && phase_ <= CalPhase::vertical; }
  CalPhase phase() const { return phase_; }
  CalProgress progress(uint64_t now_us) const;

  // True when a progress report is due at now_us: on every phase change, kProgressIntervalUs
  // after the last report, or 1 % of the samples / generations after it. mark_reported()
  // restarts the counters.
  bool progress_due(uint64_t now_us) const;
  void mark_reported(uint64_t now_us);

  // True once, when the run ended (done, failed, cancelled) and its end was not yet taken.
  bool take_ended();

  const CalOutcome& outcome() const { return outcome_; }
  // Lets the App alter the result before it is checked and reported (the emulator's
  // wrong-result fault).
  ahrs::core::GaResult& mutable_result() { return outcome_.result; }

  // The dataset of the last run: its samples so far while collecting, complete after.
  bool has_dataset() const { return phase_ != CalPhase::idle; }
  const ahrs::core::Dataset& dataset() const { return data_; }
  uint32_t dataset_id() const { return dataset_id_; }
  uint32_t dataset_crc() const { return crc_; }  // CRC-32C of the samples so far
  // The coverage gate's figure on the samples so far (coverage.hpp), judged again at every 1 %
  // of the collection; after collection, that of the whole dataset.
  float coverage() const { return live_.figure; }
  uint32_t rejected_samples() const { return rejected_; }  // by min_angle_deg
  const CalJobSettings& settings() const { return settings_; }

 private:
  void set_phase(CalPhase p);
  uint32_t slice_generations() const;
  void judge_coverage();
  bool covered() const;
  bool finish_ga(uint64_t now_us);
  void finish_refinement(uint64_t now_us);
  void end_fit(uint64_t now_us);
  void finish_vertical(uint64_t now_us);

  CalPhase phase_ = CalPhase::idle;
  bool phase_changed_ = false;
  bool ended_ = false;
  CalJobSettings settings_{};
  ahrs::core::Dataset data_{};  // the one dataset buffer: 4096 × 12 B = 48 KB
  ahrs::core::Normalisation norm_{};
  ahrs::core::GaRun ga_{};      // population, subset, draw tables: 15,304 B
  ahrs::core::RefineRun refine_{};  // about 1.3 KB
  ahrs::core::VerticalRun vertical_{};
  CalOutcome outcome_{};
  uint32_t dataset_id_ = 0;
  uint32_t crc_ = 0;
  uint32_t offered_ = 0;        // readings offered while collecting (for the divider)
  uint32_t rejected_ = 0;       // readings the divider kept but min_angle_deg refused
  float min_cos_ = -2.0f;       // cos(min_angle_deg); below -1: acceptance off
  uint64_t start_us_ = 0;
  uint64_t ga_start_us_ = 0;
  uint64_t reported_us_ = 0;
  uint32_t reported_generation_ = 0;
  uint32_t reported_samples_ = 0;
  CoverageMeter coverage_{};   // the centre for min_angle_deg
  CoverageVerdict live_{};     // the coverage gate on the first judged_count_ samples
  uint32_t judged_count_ = 0;
};

}  // namespace ahrs::app
