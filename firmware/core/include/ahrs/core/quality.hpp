// Coverage and quality gates of a calibration: the one implementation the board (firmware/app),
// the daemon (ahrsd) and magcal all call, so a calibration passes or fails the same way on every
// path that stores it. A good fitness is not a good calibration: on data from a board that could
// not tumble, the fit reaches a tiny residual with parameters the data never determined.
//
// Coverage has two parts:
//  - the share of 32 equal-area cells of field directions hit (4 bands of equal z, Archimedes, ×
//    8 sectors of 45°), around the normalisation centre: a coarse "where to turn the board next";
//  - per-parameter determination: the standard error of every fitted gene from JᵀJ of the
//    fitness at a solution (the residual 1 - |X| and, with the accelerometer term, the weighted
//    dip-cosine deviations), divided by the standard error the same number of samples spread
//    uniformly over the full sphere would give with the magnitude term alone (√3 for Δx, √6 for
//    k_ii, √15 for k_ij per unit noise; derived from the sphere's moments E[u_i²] = 1/3,
//    E[u_i⁴] = 1/5, E[u_i²u_j²] = 1/15). A ratio of 1 is as good as a full tumble; a singular
//    direction (e.g. Δx2 from a board that only yaws) is kUndetermined.
//
// Portable (board and host): no heap, no exceptions; double for JᵀJ (as the sphere fit),
// no libm beyond sqrtf. The same inputs give the same verdict and the same chosen gene mask on
// the board and on the host (fixed order of operations), so a host replay of gene_mask 0
// ("choose by coverage") fits the same reduced model as the board.
#pragma once
#include <cstdint>

#include "ahrs/core/dataset.hpp"
#include "ahrs/core/model.hpp"
#include "ahrs/core/normalise.hpp"

namespace ahrs::core {

inline constexpr uint32_t kCoverageCells = 32;
// Determination ratio of a gene the data do not determine at all (singular JᵀJ).
inline constexpr float kUndetermined = 1e30f;

// Cell (0..31) of a direction (x, y, z), any length > 0: band = which quarter of z/|v| in
// [-1, 1], sector = which 45° of the azimuth.
uint32_t coverage_cell(float x, float y, float z);
// Number of cells set in a cell bitmap, and their share of all cells (0..1).
uint32_t cells_hit(uint32_t cells);
float coverage_share(uint32_t cells);

// Cell bitmap of a dataset's normalised samples (directions from the normalisation centre).
uint32_t dataset_cells(const Dataset& data, const Normalisation& n);

struct Determination {
  uint16_t mask = 0;        // genes evaluated (the model fitted)
  uint16_t determined = 0;  // genes of `mask` with ratio <= the limit given
  float ratio[kGeneCount] = {};  // 0 outside `mask`; kUndetermined when singular
};

// Determination of the genes of `mask` at solution g over the dataset. dip_weight > 0 (and an
// accelerometer in the dataset) adds the accelerometer term's rows, as the GA's fitness does,
// with its samples selected by accel_tolerance (gravity_direction). Cost: one pass, ~60 double
// multiply-adds per sample.
Determination determination(const Genes& g, const Dataset& data, const Normalisation& n,
                            uint16_t mask, float limit, float dip_weight = 0.0f,
                            float accel_tolerance = 0.1f);

// Everything the gates and the reports need about coverage.
struct Coverage {
  uint32_t cells = 0;  // bitmap
  float share = 0.0f;  // cells_hit / kCoverageCells
  Determination det{};
};

struct GateLimits {
  // Field radius: mean |X| of the corrected samples times the normalisation scale and the
  // dataset's mag_scale, in the dataset's input unit (µT on a board). The Earth's field is
  // 22–67 µT; outside 15–100 the board is next to iron or the sensor's scale is wrong.
  float radius_min = 15.0f;
  float radius_max = 100.0f;
  float gain_max = 0.75f;          // |k_ii| (the GA's bound is 0.9)
  float off_diagonal_max = 0.4f;   // |k_ij|, i != j (the GA's bound is 0.5)
  float residual_max = 0.05f;      // rms of 1 - |X|, normalised units (5 % of the field)
  // Coverage: every fitted gene's determination ratio at most this, and at least this share of
  // the cells for the full model (a gene of Δx2, k20, k21, k22 fitted) or for a reduced one.
  float determination_max = 8.0f;
  float coverage_min_full = 0.25f;
  float coverage_min_reduced = 0.125f;
  float dip_spread_max_deg = 2.0f;  // standard deviation of the dip (accelerometer data only)
  // The residual and the dip spread are judged against the sensor's own noise, measured from
  // consecutive samples (sample_noise): a good calibration leaves about the noise, an error of
  // the calibration follows the orientation and adds to it. Each passes when at most the larger
  // of its limit above and noise_factor times its noise, the latter capped at the ceiling (a
  // sensor that noisy is refused whatever the fit).
  float noise_factor = 1.5f;
  float residual_ceiling = 0.15f;
  float dip_spread_ceiling_deg = 6.0f;
  // The noise is measurable only when consecutive samples are close in direction (a recording of
  // a turning board, not samples in random order): the corrected field's own noise per axis from
  // consecutive samples at most this (normalised units; random directions give about 0.58).
  // Otherwise the fixed limits alone apply.
  float noise_smooth_max = 0.2f;
};

// The gates in the order of their protocol codes: code = 0x40 + index, quality bit = 1 << index.
enum class Gate : uint8_t {
  field_radius = 0,
  gain_range = 1,
  off_diagonal = 2,
  residual = 3,
  coverage = 4,
  dip_spread = 5,
  mirror = 6,
  degenerate = 7,
};
inline constexpr uint8_t kGateCount = 8;
inline constexpr uint32_t gate_bit(Gate g) { return 1u << static_cast<uint8_t>(g); }

// The figures the gates were decided on (reported with every calibration).
struct QualityFigures {
  float field_radius = 0.0f;    // input units (0 for an upload checked without a dataset)
  float rms = 0.0f;             // normalised units
  // Noise of 1 - |X| from consecutive samples, normalised units; 0 when not measurable
  // (GateLimits::noise_smooth_max).
  float rms_noise = 0.0f;
  float residual_limit = 0.0f;  // the residual gate's limit applied (GateLimits)
  // Standard deviation of the dip angle, from that of its sine c (fitness.hpp) over cos(dip);
  // 0 without accelerometer samples.
  float dip_spread_deg = 0.0f;
  float dip_noise_deg = 0.0f;        // noise of the dip from consecutive samples
  float dip_spread_limit_deg = 0.0f;  // the dip-spread gate's limit applied (GateLimits)
  uint32_t dip_count = 0;
  Coverage coverage{};
};

struct GateVerdict {
  bool ok = true;
  Gate first = Gate::field_radius;  // the first failure (meaningful when !ok)
  uint32_t reasons = 0;             // gate_bit() of every failed gate
  uint32_t detail = 0;              // for the first failure: the gene index, when one applies
  QualityFigures figures{};
};

// Gates checked in this order, the first failure reported: mirror and degenerate from the genes
// alone (a diagonal of I - K not positive or near 0, a gene outside the mask not 0: the solution
// itself is invalid), then the root cause of most bad fits, coverage (a fit on data that do not
// determine it is refused for coverage, whatever else is wrong with it), then degenerate from
// the data (every sample corrected towards one point), gain_range, off_diagonal, field_radius,
// residual, dip_spread.
// Genes outside gene_mask must be 0 (else degenerate, detail = gene). A reduced model (none of
// Δx2, k20, k21, k22 fitted) determines no vertical: only the field radius maximum applies to it
// and no dip spread. dip_weight and
// accel_tolerance as for the GA: the accelerometer rows enter the determination only with
// dip_weight > 0; the dip spread is checked whenever the dataset has accelerometer samples.
GateVerdict check_gates(const Genes& g, uint16_t gene_mask, const Dataset& data,
                        const Normalisation& n, const GateLimits& limits, float dip_weight = 0.0f,
                        float accel_tolerance = 0.1f);

// The coverage and field_radius gates alone, with check_gates' figures for them (coverage,
// field_radius; the rest stay 0) and its reasons for them: what can be judged of samples before
// the fit, at a third of check_gates' passes over the data, which the board judges at every 1 %
// of a collection.
GateVerdict check_coverage(const Genes& g, uint16_t gene_mask, const Dataset& data,
                           const Normalisation& n, const GateLimits& limits,
                           float dip_weight = 0.0f, float accel_tolerance = 0.1f);

// The gates that need no dataset (a host upload the board checks): mirror, degenerate
// (diagonal of I - K, genes outside the mask), gain_range, off_diagonal.
GateVerdict check_parameters(const Genes& g, uint16_t gene_mask, const GateLimits& limits);

// The model the coverage determines (gene_mask 0 in cal_start): all nine genes when every one is
// within limits.determination_max at g0 = 0 (the normalised data, before the fit) and the cells
// reach coverage_min_full; else the yaw-only set when that is determined; else all nine (which
// the coverage gate then refuses, naming the first undetermined gene).
uint16_t choose_gene_mask(const Dataset& data, const Normalisation& n, const GateLimits& limits,
                          float dip_weight = 0.0f, float accel_tolerance = 0.1f);

// Noise of a per-sample quantity v_i (i in dataset order) from its second differences
// e_i = v_{i+1} - 2 v_i + v_{i-1}: whatever varies smoothly with the orientation (a calibration
// error, a slow turn) cancels in them, white noise of sd s gives E[e²] = 6 s². value(i, v)
// returns false for a sample without the quantity; only runs of three valid consecutive samples
// count. Two passes: the second leaves out e² above 9 times the first pass's mean (a jerk of the
// board, a skipped stretch of samples), so a few of them cannot pass a bad fit. Float sums in
// blocks of 64, added into double (as determination): the same result on board and host.
// 0 with fewer than 3 runs.
template <class F>
float sample_noise(uint32_t count, F&& value);

// Each gate's identifier, as magcal's JSON and messages write it ("field_radius", ... "mirror",
// "degenerate"), and a short English sentence; the host's tools add their own detail after it.
// Static storage, never null.
const char* gate_name(Gate g);
const char* gate_text(Gate g);

template <class F>
float sample_noise(uint32_t count, F&& value) {
  float cut = 0.0f;  // pass 0: none
  float result = 0.0f;
  for (int pass = 0; pass < 2; ++pass) {
    double total = 0.0;
    float block = 0.0f;
    uint32_t in_block = 0, used = 0, run = 0;
    float v0 = 0.0f, v1 = 0.0f;
    for (uint32_t i = 0; i < count; ++i) {
      float v = 0.0f;
      if (!value(i, v)) {
        run = 0;
        continue;
      }
      if (++run >= 3) {
        const float e = v - 2.0f * v1 + v0;
        const float e2 = e * e;
        if (pass == 0 || e2 <= cut) {
          block += e2;
          ++used;
          if (++in_block == 64) {
            total += static_cast<double>(block);
            block = 0.0f;
            in_block = 0;
          }
        }
      }
      v0 = v1;
      v1 = v;
    }
    total += static_cast<double>(block);
    if (used < 3) return result;
    const float mean = static_cast<float>(total / static_cast<double>(used));
    cut = 9.0f * mean;
    result = __builtin_sqrtf(mean / 6.0f);
  }
  return result;
}

}  // namespace ahrs::core
