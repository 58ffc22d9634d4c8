// The quality gate's checks and the dip figures reported with every result.
#include <gtest/gtest.h>

#include "ahrs/app/quality.hpp"
#include "scripts.hpp"

using ahrs::app::CalibrationRecord;
using ahrs::app::dip_stats;
using ahrs::app::gate_upload;
using ahrs::protocol::ErrorCode;

TEST(FirmwareQuality, UploadGateChecksTheParametersWithTheirOwnCodes) {
  CalibrationRecord c;
  c.norm.scale = 500;
  c.source = ahrs::protocol::CalSource::host_upload;
  EXPECT_EQ(gate_upload(c).status, ErrorCode::ok);
  c.genes.s[ahrs::core::kK11] = 0.97f;  // 1 - k11 = 0.03: the y axis nearly flattened
  ahrs::app::GateVerdict v = gate_upload(c);
  EXPECT_EQ(v.status, ErrorCode::degenerate_solution);
  EXPECT_EQ(v.detail, static_cast<uint32_t>(ahrs::core::kK11));
  // Every failed gate is in quality_reasons: the gain is beyond the board's 0.75 too.
  EXPECT_EQ(v.reasons, ahrs::protocol::quality_bit(ErrorCode::degenerate_solution) |
                           ahrs::protocol::quality_bit(ErrorCode::gain_range));
  c.genes.s[ahrs::core::kK11] = 0.0f;
  c.genes.s[ahrs::core::kK22] = 1.0f;  // 1 - k22 = 0: mirrored / collapsed z
  v = gate_upload(c);
  EXPECT_EQ(v.status, ErrorCode::mirror_solution);
  EXPECT_EQ(v.detail, static_cast<uint32_t>(ahrs::core::kK22));
  c.genes.s[ahrs::core::kK22] = 0.0f;
  c.genes.s[ahrs::core::kK21] = 0.4f;  // at the bound
  EXPECT_EQ(gate_upload(c).status, ErrorCode::ok);
  c.genes.s[ahrs::core::kK21] = -0.45f;
  v = gate_upload(c);
  EXPECT_EQ(v.status, ErrorCode::off_diagonal);
  EXPECT_EQ(v.detail, static_cast<uint32_t>(ahrs::core::kK21));
  c.genes.s[ahrs::core::kK21] = 0.0f;
  c.genes.s[ahrs::core::kK00] = -0.8f;
  v = gate_upload(c);
  EXPECT_EQ(v.status, ErrorCode::gain_range);
  EXPECT_EQ(v.detail, static_cast<uint32_t>(ahrs::core::kK00));
  // A reduced model with a gene outside it that is not 0: it would be reported as calibrated.
  c.genes.s[ahrs::core::kK00] = 0.1f;
  c.gene_mask = ahrs::core::kYawGenes;
  EXPECT_EQ(gate_upload(c).status, ErrorCode::ok);
  c.genes.s[ahrs::core::kDx2] = 0.02f;
  v = gate_upload(c);
  EXPECT_EQ(v.status, ErrorCode::degenerate_solution);
  EXPECT_EQ(v.detail, static_cast<uint32_t>(ahrs::core::kDx2));
}

TEST(FirmwareQuality, DipOfAStillBoardIsTheInclination) {
  static ahrs::core::Dataset d;
  d.count = 0;
  d.mag_scale = 0.1f;
  d.acc_scale = 1.0f / 4096.0f;
  for (double yaw = 0; yaw < 360; yaw += 15)
    for (double pitch : {-60.0, -20.0, 0.0, 30.0, 70.0})
      for (double roll : {-120.0, -10.0, 0.0, 45.0, 170.0}) {
        const ahrs::app::SensorReading r = fw_test::attitude_reading(yaw, pitch, roll);
        for (int i = 0; i < 3; ++i) {
          d.samples[d.count].mag[i] = r.mag[i];
          d.samples[d.count].acc[i] = r.acc[i];
        }
        ++d.count;
      }
  const ahrs::core::Genes identity{};
  const ahrs::core::Normalisation norm{{0, 0, 0}, 500};
  const ahrs::app::DipStats s = dip_stats(identity, norm, d);
  EXPECT_EQ(s.count, d.count);
  EXPECT_NEAR(s.mean_deg, fw_test::kInclinationDeg, 0.05);
  EXPECT_LT(s.spread_deg, 0.05f);  // only the rounding of counts
  EXPECT_GT(s.spread_deg, 0.0f);
  // A hard-iron offset left uncorrected makes the dip wander with the attitude.
  const ahrs::core::Normalisation off{{60, -40, 0}, 500};
  EXPECT_GT(dip_stats(identity, off, d).spread_deg, 2.0f);
  // Without accelerometer data there is no dip.
  d.acc_scale = 0.0f;
  EXPECT_EQ(dip_stats(identity, norm, d).count, 0u);
}
