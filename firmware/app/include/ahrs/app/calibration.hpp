// A magnetometer calibration as the board holds, applies, stores and reports it: the nine genes of
// the paper's model in normalised units plus the normalisation that maps counts to those units,
// and where it came from (an on-device GA run, with what is needed to replay it, or a host upload).
#pragma once
#include <cstdint>

#include "ahrs/core/dataset.hpp"
#include "ahrs/core/model.hpp"
#include "ahrs/core/normalise.hpp"
#include "ahrs/protocol/types.hpp"

namespace ahrs::app {

using ahrs::protocol::CalSource;  // none, on_device_ga (dataset_id, crc, seed identify it), host_upload
using ahrs::protocol::FitMethod;

struct CalibrationRecord {
  ahrs::core::Genes genes{};
  ahrs::core::Normalisation norm{};
  float fitness_rms = 0.0f;    // over the whole dataset, normalised units (0 when unknown)
  uint32_t generations = 0;    // GA generations run (0 for host uploads)
  uint64_t seed = 0;           // GA seed (0 for host uploads)
  uint32_t dataset_id = 0;     // which collected dataset (0 for host uploads)
  uint32_t dataset_crc = 0;    // CRC-32C of its little-endian 12-byte samples
  uint32_t sample_count = 0;   // samples in that dataset
  CalSource source = CalSource::none;
  FitMethod method = FitMethod::unknown;  // estimator that produced it
  uint16_t gene_mask = 0x01ff; // bit i: gene i fitted; the others are 0 and not calibrated
};

// Counts to the calibrated field in normalised units (≈ unit length):
//   n = (counts - centre) / scale,  corrected = n - K·n - ΔX.
inline ahrs::core::Vec3f apply_calibration(const CalibrationRecord& c, const int16_t mag[3]) {
  ahrs::core::RawSample s{};
  for (int i = 0; i < 3; ++i) s.mag[i] = mag[i];
  const ahrs::core::Vec3f n = ahrs::core::normalised(c.norm, 1.0f / c.norm.scale, s);
  return ahrs::core::correct(c.genes, n);
}

// Serialised size of a record (see record_encode); the NV slot and the protocol carry this form.
inline constexpr uint32_t kRecordBytes = 9 * 4 + 4 * 4 + 4 + 4 + 8 + 4 + 4 + 4 + 1 + 1 + 2;

// Little-endian, field by field in declaration order, independent of the compiler's layout.
void record_encode(const CalibrationRecord& c, uint8_t out[kRecordBytes]);
// False when a float is not finite, the scale not positive, the source unknown or the gene mask
// has bits beyond the nine genes.
[[nodiscard]] bool record_decode(const uint8_t in[kRecordBytes], CalibrationRecord& out);

}  // namespace ahrs::app
