// Calibration messages (types 0x20-0x27): start, progress, result, cancel, get/set, store/erase.
//
// Genes are the paper's solution vector S = {Δx0, Δx1, Δx2, k00, k10, k11, k20, k21, k22} in
// NORMALISED units: n = (counts - centre) / scale, corrected = n - K·n - ΔX (unit field).
// Field order here IS the wire order; units and ranges are in PROTOCOL.md.
#pragma once
#include <cstdint>

#include "ahrs/protocol/msg_link.hpp"
#include "ahrs/protocol/types.hpp"

namespace ahrs::protocol {

namespace msg_type {
inline constexpr MsgType cal_start{0x20};
inline constexpr MsgType cal_status{0x21};
inline constexpr MsgType cal_result{0x22};
inline constexpr MsgType cal_cancel{0x23};
inline constexpr MsgType cal_get{0x24};
inline constexpr MsgType cal_set{0x25};
inline constexpr MsgType cal_store{0x26};
inline constexpr MsgType cal_erase{0x27};
inline constexpr MsgType cal_start_vertical{0x2a};
}  // namespace msg_type

inline constexpr uint8_t kGeneCount = 9;
inline constexpr uint16_t kAllGenes = 0x01ff;  // gene_mask with all nine genes fitted
inline constexpr uint8_t kAutoSlot = 0xff;      // cal_store: the board picks; cal_erase: both
inline constexpr uint8_t kNoSlot = 0xff;

// Starts an on-device calibration: collect a dataset, then run the GA. Ack value = dataset_id
// of the new run. The GA fields are authoritative whatever the preset (the host fills them from
// the preset; both sides link the same ahrs_core presets). Defaults: Table 1 of the paper.
struct CalStart {
  static constexpr const char* kName = "cal_start";
  static constexpr MsgType kType = msg_type::cal_start;
  static constexpr uint8_t kKinds = kAsRequest;
  CalMethod method = CalMethod::on_device_ga;
  Preset preset = Preset::paper;
  uint16_t dataset_size = 4096;      // samples to collect, 9 .. Info.dataset_capacity
  uint16_t sample_divider = 1;       // keep one sensor sample in this many, >= 1
  uint16_t collect_timeout_s = 0;    // device seconds; 0 = no timeout
  uint16_t gene_mask = kAllGenes;    // bit i: gene i fitted (others fixed at 0); 0 = by coverage
  uint16_t population = 32;
  uint16_t subset = 64;
  uint32_t generations = 7500;
  uint16_t elite = 2;
  float mutation_probability = 1.0f / 9.0f;
  float crossover_probability = 0.8f;
  float h0 = 0.1f;           // initial mutation step
  float tolerance = 0.018f;  // t: mutation step at the last generation
  Selection selection = Selection::roulette;
  uint16_t tournament_size = 2;
  float bound_bias = 1.0f;  // |Δx_i| bound, normalised units
  float bound_gain = 0.5f;  // |k_ii| bound, < 1
  float bound_misalignment = 0.5f;  // |k_ij| bound, i > j
  uint64_t seed = 1;
  float field_ut = 0;             // > 0: normalise by this field strength; 0: sphere fit
  bool use_accelerometer = false; // add the gravity-field angle (dip) term to the fitness
  float accel_weight = 0;         // weight of that term (0 with use_accelerometer = false)
  float min_angle_deg = 0;        // sample acceptance: min angle to kept samples; 0 = keep all
  float coverage_target = 0;      // [0, 1]: stop collecting once covered; 0 = by size only
  // on_device_ga_lm: refinement trials at most, 1..100; on_device_ga: 0.
  uint16_t refine_iterations = 0;
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.method, "method");
    v(m.preset, "preset");
    v(m.dataset_size, "dataset_size");
    v(m.sample_divider, "sample_divider");
    v(m.collect_timeout_s, "collect_timeout_s");
    v(m.gene_mask, "gene_mask");
    v(m.population, "population");
    v(m.subset, "subset");
    v(m.generations, "generations");
    v(m.elite, "elite");
    v(m.mutation_probability, "mutation_probability");
    v(m.crossover_probability, "crossover_probability");
    v(m.h0, "h0");
    v(m.tolerance, "tolerance");
    v(m.selection, "selection");
    v(m.tournament_size, "tournament_size");
    v(m.bound_bias, "bound_bias");
    v(m.bound_gain, "bound_gain");
    v(m.bound_misalignment, "bound_misalignment");
    v(m.seed, "seed");
    v(m.field_ut, "field_ut");
    v(m.use_accelerometer, "use_accelerometer");
    v(m.accel_weight, "accel_weight");
    v(m.min_angle_deg, "min_angle_deg");
    v(m.coverage_target, "coverage_target");
    v(m.refine_iterations, "refine_iterations");
  }
};

// Asks for the current cal_progress (reply), e.g. after the host reconnected.
struct CalStatus {
  static constexpr const char* kName = "cal_status";
  static constexpr MsgType kType = msg_type::cal_status;
  static constexpr uint8_t kKinds = kAsRequest;
  template <class V, class M>
  static constexpr void fields(V&, M&) {}
};

// Sent as an event at least every 250 ms of device time (or 1 % of generations) while a run
// collects or fits, once at each phase change, and as the reply to cal_status.
struct CalProgress {
  static constexpr const char* kName = "cal_progress";
  static constexpr MsgType kType = msg_type::cal_status;
  static constexpr uint8_t kKinds = kAsReply | kAsEvent;
  uint32_t dataset_id = 0;  // the run (0: none since boot)
  CalPhase phase = CalPhase::idle;
  uint16_t samples_collected = 0;
  uint16_t samples_target = 0;
  float coverage = 0;  // [0, 1] fraction of the sphere of field directions covered
  uint32_t generation = 0;
  uint32_t generations = 0;
  float best_fitness = 0;   // F of the best individual on the last subset
  float mutation_step = 0;  // h_i
  uint64_t elapsed_us = 0;  // device time since cal_start
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.dataset_id, "dataset_id");
    v(m.phase, "phase");
    v(m.samples_collected, "samples_collected");
    v(m.samples_target, "samples_target");
    v(m.coverage, "coverage");
    v(m.generation, "generation");
    v(m.generations, "generations");
    v(m.best_fitness, "best_fitness");
    v(m.mutation_step, "mutation_step");
    v(m.elapsed_us, "elapsed_us");
  }
};

// Asks for the last run's cal_result (reply); nack no_dataset when there was none.
struct CalResultGet {
  static constexpr const char* kName = "cal_result_get";
  static constexpr MsgType kType = msg_type::cal_result;
  static constexpr uint8_t kKinds = kAsRequest;
  template <class V, class M>
  static constexpr void fields(V&, M&) {}
};

// The outcome of a run: sent once as an event when the run ends, and as the reply to
// cal_result_get. A result with status != ok is never applied.
struct CalResult {
  static constexpr const char* kName = "cal_result";
  static constexpr MsgType kType = msg_type::cal_result;
  static constexpr uint8_t kKinds = kAsReply | kAsEvent;
  uint32_t dataset_id = 0;
  ErrorCode status = ErrorCode::ok;  // ok, cancelled, collect_timeout, fit_failed or a gate
  uint16_t gene_mask = kAllGenes;    // genes actually fitted (the others are 0, not calibrated)
  float genes[kGeneCount] = {};
  float centre[3] = {};  // counts
  float scale = 0;       // counts per unit field
  float sse = 0;         // Σ (1 - |X|)² over the whole dataset
  float rms = 0;         // sqrt(sse / n)
  float mean_abs = 0;    // Σ |1 - |X|| / n
  uint32_t generations = 0;
  uint64_t elapsed_us = 0;  // device time of the fit (the GA and the refinement)
  uint64_t seed = 0;
  uint16_t dataset_count = 0;
  uint32_t dataset_crc = 0;  // CRC-32C of the dataset's 12-byte little-endian samples
  float coverage = 0;        // [0, 1]
  uint32_t quality_reasons = 0;  // quality_bit() of every gate that failed
  float dip_deg = 0;         // mean angle field-below-horizontal, corrected; 0 without acc
  float dip_spread_deg = 0;  // its standard deviation; 0 without accelerometer
  // The method run; with on_device_ga_lm `genes` and the fitness above are the refined ones, and:
  CalMethod method = CalMethod::on_device_ga;
  uint16_t refine_trials = 0;       // refinement trials made (0: GA alone)
  float ga_genes[kGeneCount] = {};  // the GA's genes before refinement (= genes: GA alone)
  float objective = 0;     // the refinement's objective at genes (F, or F_w with the accel term)
  float ga_objective = 0;  // the same at ga_genes (0: GA alone)
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.dataset_id, "dataset_id");
    v(m.status, "status");
    v(m.gene_mask, "gene_mask");
    v(m.genes, "genes");
    v(m.centre, "centre");
    v(m.scale, "scale");
    v(m.sse, "sse");
    v(m.rms, "rms");
    v(m.mean_abs, "mean_abs");
    v(m.generations, "generations");
    v(m.elapsed_us, "elapsed_us");
    v(m.seed, "seed");
    v(m.dataset_count, "dataset_count");
    v(m.dataset_crc, "dataset_crc");
    v(m.coverage, "coverage");
    v(m.quality_reasons, "quality_reasons");
    v(m.dip_deg, "dip_deg");
    v(m.dip_spread_deg, "dip_spread_deg");
    v(m.method, "method");
    v(m.refine_trials, "refine_trials");
    v(m.ga_genes, "ga_genes");
    v(m.objective, "objective");
    v(m.ga_objective, "ga_objective");
  }
};

// cal_start with the field's inclination at the board's place, which the host knows (the World
// Magnetic Model): for a vehicle that can only yaw. When the run's model is the reduced one
// (gene_mask kYawGenes, given or chosen by coverage), the board then fits the vertical axis
// (Δx2, k20, k21) from the dip (core/vertical.hpp) after the GA and the refinement; otherwise the
// run is cal_start's. Needs an accelerometer. Info.capabilities has capability::vertical_fit.
struct CalStartVertical {
  static constexpr const char* kName = "cal_start_vertical";
  static constexpr MsgType kType = msg_type::cal_start_vertical;
  static constexpr uint8_t kKinds = kAsRequest;
  CalStart start{};
  float sin_inclination = 0;  // sine of the inclination, positive below the horizontal
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.start, "start");
    v(m.sin_inclination, "sin_inclination");
  }
};

// Cancels the run collecting or fitting (ack; nack not_running). The run ends with a
// cal_result event of status cancelled.
struct CalCancel {
  static constexpr const char* kName = "cal_cancel";
  static constexpr MsgType kType = msg_type::cal_cancel;
  static constexpr uint8_t kKinds = kAsRequest;
  template <class V, class M>
  static constexpr void fields(V&, M&) {}
};

// A calibration as the board applies it: corrected = n - K·n - ΔX, n = (counts - centre)/scale.
struct CalParams {
  static constexpr const char* kName = "cal_params";
  CalSource source = CalSource::none;
  FitMethod method = FitMethod::unknown;
  uint16_t gene_mask = kAllGenes;
  float genes[kGeneCount] = {};
  float centre[3] = {};  // counts
  float scale = 0;       // counts per unit field (> 0 unless source = none)
  float rms = 0;         // fitness rms of the fit that produced it
  uint32_t dataset_id = 0;  // run or host record it came from (0: unknown)
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.source, "source");
    v(m.method, "method");
    v(m.gene_mask, "gene_mask");
    v(m.genes, "genes");
    v(m.centre, "centre");
    v(m.scale, "scale");
    v(m.rms, "rms");
    v(m.dataset_id, "dataset_id");
  }
};

struct CalGet {
  static constexpr const char* kName = "cal_get";
  static constexpr MsgType kType = msg_type::cal_get;
  static constexpr uint8_t kKinds = kAsRequest;
  template <class V, class M>
  static constexpr void fields(V&, M&) {}
};

// Reply to cal_get: the active calibration (all zero with state none) and the slots.
struct CalStateReply {
  static constexpr const char* kName = "cal_state";
  static constexpr MsgType kType = msg_type::cal_get;
  static constexpr uint8_t kKinds = kAsReply;
  CalState state = CalState::none;
  uint8_t active_slot = kNoSlot;  // slot holding the active calibration, or 0xff
  CalParams params{};
  SlotInfo slots[kSlotCount] = {};
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.state, "state");
    v(m.active_slot, "active_slot");
    v(m.params, "params");
    v(m.slots, "slots");
  }
};

// Makes these parameters the active calibration (not stored until cal_store). source must not
// be none. Ack; nack bad_value, busy, or a quality-gate code the board checks on its own.
struct CalSet {
  static constexpr const char* kName = "cal_set";
  static constexpr MsgType kType = msg_type::cal_set;
  static constexpr uint8_t kKinds = kAsRequest;
  CalParams params{};
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.params, "params");
  }
};

// Stores the active calibration in slot 0 or 1, or kAutoSlot (the older or invalid slot, so
// the newest valid copy survives a power loss). Reply cal_stored; nack not_calibrated,
// storage_failure, busy.
struct CalStore {
  static constexpr const char* kName = "cal_store";
  static constexpr MsgType kType = msg_type::cal_store;
  static constexpr uint8_t kKinds = kAsRequest;
  uint8_t slot = kAutoSlot;
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.slot, "slot");
  }
};

struct CalStored {
  static constexpr const char* kName = "cal_stored";
  static constexpr MsgType kType = msg_type::cal_store;
  static constexpr uint8_t kKinds = kAsReply;
  uint8_t slot = 0;
  uint32_t sequence = 0;  // the slot's new sequence number
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.slot, "slot");
    v(m.sequence, "sequence");
  }
};

// Erases slot 0 or 1, or both with kAutoSlot. Ack value = bit mask of slots erased. The active
// calibration stays applied (state becomes active).
struct CalErase {
  static constexpr const char* kName = "cal_erase";
  static constexpr MsgType kType = msg_type::cal_erase;
  static constexpr uint8_t kKinds = kAsRequest;
  uint8_t slot = kAutoSlot;
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.slot, "slot");
  }
};

}  // namespace ahrs::protocol
