// The calibration core's coverage measure and quality gates (ahrs/core/quality.hpp), shared by
// the board, ahrsd and magcal: every gate made to fail on purpose, on data whose truth is known.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <set>
#include <string>

#include "../core/tilted_data.hpp"
#include "ahrs/app/quality.hpp"
#include "ahrs/core/quality.hpp"
#include "ahrs/protocol/registry.hpp"

namespace core = ahrs::core;
using core::Gate;

namespace {

constexpr double kPi = 3.141592653589793;

// A board without soft or hard iron (so the true genes are 0), in a 50 µT field of 70°
// inclination, with the paper's noise, pitch and roll within ±envelope.
std::unique_ptr<core::Dataset> clean(double envelope_deg, uint64_t seed = 5) {
  ahrs::test::TiltedBoard b;
  for (auto& row : b.kd)
    for (double& v : row) v = 0;
  for (double& h : b.hard) h = 0;
  return b.manoeuvre(envelope_deg, seed);
}

core::Normalisation norm_of(const core::Dataset& d) {
  core::Normalisation n{};
  EXPECT_EQ(core::normalise_sphere_fit(d, n), core::Status::ok);
  return n;
}

// Unit directions spread evenly over the whole sphere (golden-angle spiral), radius 1000 counts.
std::unique_ptr<core::Dataset> sphere(uint32_t count) {
  auto d = std::make_unique<core::Dataset>();
  d->count = count;
  d->mag_scale = 0.05f;
  for (uint32_t i = 0; i < count; ++i) {
    const double z = 1 - 2 * (i + 0.5) / count;
    const double rho = std::sqrt(1 - z * z);
    const double phi = i * kPi * (3 - std::sqrt(5.0));
    const double v[3] = {rho * std::cos(phi), rho * std::sin(phi), z};
    for (int k = 0; k < 3; ++k) d->samples[i].mag[k] = static_cast<int16_t>(std::lround(1000 * v[k]));
  }
  return d;
}

}  // namespace

TEST(CoreCoverage, CellsAreBandsOfEqualZTimesSectorsOf45Degrees) {
  EXPECT_EQ(core::coverage_cell(1, 0.1f, 0.9f), 3u * 8u + 0u);   // top band, first sector
  EXPECT_EQ(core::coverage_cell(0.1f, 1, -0.9f), 0u * 8u + 1u);  // bottom band, |y| > |x|
  EXPECT_EQ(core::coverage_cell(-1, -0.1f, 0.2f), 2u * 8u + 6u); // x < 0, y < 0
  EXPECT_EQ(core::coverage_cell(1, -0.1f, -0.2f), 1u * 8u + 2u);
  EXPECT_EQ(core::cells_hit(0xf0f0u), 8u);
  EXPECT_FLOAT_EQ(core::coverage_share(0xffffffffu), 1.0f);
  EXPECT_FLOAT_EQ(core::coverage_share(0x000000ffu), 0.25f);
}

TEST(CoreCoverage, FullSphereHitsEveryCellAndACapOnlyItsBand) {
  auto full = sphere(2000);
  EXPECT_FLOAT_EQ(core::coverage_share(core::dataset_cells(*full, norm_of(*full))), 1.0f);
  // ±30° of pitch and roll at 70° inclination: the field stays within about 41° of the body's
  // z axis, so in the top band (z/|v| > 0.5) and a little of the next, never below the horizon.
  auto cap = clean(30);
  const uint32_t cells = core::dataset_cells(*cap, norm_of(*cap));
  EXPECT_EQ(cells & 0xff000000u, 0xff000000u);
  EXPECT_EQ(cells & 0x0000ffffu, 0u);
  EXPECT_LE(core::coverage_share(cells), 0.5f);
}

TEST(CoreCoverage, FullSphereDeterminesEveryGeneAsTheReference) {
  // The reference values (√3, √6, √15 per unit noise) are the full sphere's: an even spread over
  // it must give ratio 1 for every gene.
  auto d = sphere(4000);
  const core::Determination det =
      core::determination(core::Genes{}, *d, norm_of(*d), core::kAllGenes, 1.5f);
  EXPECT_EQ(det.mask, core::kAllGenes);
  EXPECT_EQ(det.determined, core::kAllGenes);
  for (int i = 0; i < core::kGeneCount; ++i) EXPECT_NEAR(det.ratio[i], 1.0, 0.03) << "gene " << i;
}

TEST(CoreCoverage, YawOnlyLeavesTheVerticalGenesUndetermined) {
  const core::GateLimits lim;
  auto d = clean(0);  // level: every field direction on one cone
  const core::Normalisation n = norm_of(*d);
  const core::Determination full =
      core::determination(core::Genes{}, *d, n, core::kAllGenes, lim.determination_max);
  EXPECT_EQ(full.determined & (1u << core::kDx2), 0u);
  EXPECT_EQ(full.determined & (1u << core::kK22), 0u);
  EXPECT_GT(full.ratio[core::kK22], 20.0f);
  // The horizontal genes alone are well determined, and that is the model chosen.
  const core::Determination reduced =
      core::determination(core::Genes{}, *d, n, core::kYawGenes, lim.determination_max);
  EXPECT_EQ(reduced.determined, core::kYawGenes);
  EXPECT_EQ(reduced.ratio[core::kDx2], 0.0f);  // not fitted: not evaluated
  EXPECT_EQ(core::choose_gene_mask(*d, n, lim), core::kYawGenes);
  EXPECT_EQ(core::choose_gene_mask(*d, n, lim, 4.0f), core::kYawGenes);
}

TEST(CoreCoverage, TheAccelerometerTermDeterminesAllNineWithin30Degrees) {
  const core::GateLimits lim;
  ahrs::test::TiltedBoard b;  // with soft and hard iron: chosen before the fit, at g = 0
  auto d = b.manoeuvre(30, 2);
  const core::Normalisation n = norm_of(*d);
  EXPECT_EQ(core::choose_gene_mask(*d, n, lim), core::kYawGenes);  // magnitude alone
  EXPECT_EQ(core::choose_gene_mask(*d, n, lim, 4.0f), core::kAllGenes);
  auto full = b.manoeuvre(180, 2);
  EXPECT_EQ(core::choose_gene_mask(*full, norm_of(*full), lim), core::kAllGenes);
}

TEST(CoreGates, TheTrueSolutionPassesEveryGate) {
  auto d = clean(180);
  const core::GateVerdict v =
      core::check_gates(core::Genes{}, core::kAllGenes, *d, norm_of(*d), core::GateLimits{});
  EXPECT_TRUE(v.ok) << core::gate_text(v.first) << " detail " << v.detail;
  EXPECT_EQ(v.reasons, 0u);
  EXPECT_NEAR(v.figures.field_radius, 50.0, 1.0);
  EXPECT_NEAR(v.figures.rms, 0.016, 0.004);
  EXPECT_GT(v.figures.dip_count, 4000u);
  EXPECT_LT(v.figures.dip_spread_deg, 2.0f);
  EXPECT_GT(v.figures.dip_spread_deg, 0.1f);  // the noise is there
  EXPECT_EQ(v.figures.coverage.det.determined, core::kAllGenes);
}

namespace {

core::GateVerdict gates_with(const core::Genes& g, uint16_t mask = core::kAllGenes,
                             float mag_scale = 0.05f) {
  static std::unique_ptr<core::Dataset> d = clean(180);
  d->mag_scale = mag_scale;
  const core::GateVerdict v = core::check_gates(g, mask, *d, norm_of(*d), core::GateLimits{});
  d->mag_scale = 0.05f;
  return v;
}

core::Genes gene(int i, float v) {
  core::Genes g{};
  g.s[i] = v;
  return g;
}

}  // namespace

TEST(CoreGates, FieldRadius) {
  const core::GateVerdict v = gates_with(core::Genes{}, core::kAllGenes, 0.005f);  // 5 µT
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.first, Gate::field_radius);
  EXPECT_EQ(v.reasons, core::gate_bit(Gate::field_radius));
  EXPECT_NEAR(v.figures.field_radius, 5.0, 0.2);
  EXPECT_EQ(gates_with(core::Genes{}, core::kAllGenes, 0.25f).first, Gate::field_radius);
}

TEST(CoreGates, GainRange) {
  const core::GateVerdict v = gates_with(gene(core::kK11, -0.8f));
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.first, Gate::gain_range);
  EXPECT_EQ(v.detail, static_cast<uint32_t>(core::kK11));
  EXPECT_NE(v.reasons & core::gate_bit(Gate::gain_range), 0u);
}

TEST(CoreGates, OffDiagonal) {
  const core::GateVerdict v = gates_with(gene(core::kK21, 0.45f));
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.first, Gate::off_diagonal);
  EXPECT_EQ(v.detail, static_cast<uint32_t>(core::kK21));
}

TEST(CoreGates, Residual) {
  // A hard-iron error of 0.12 field: |X| varies by about ±12 %.
  const core::GateVerdict v = gates_with(gene(core::kDx0, 0.12f));
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.first, Gate::residual);
  EXPECT_GT(v.figures.rms, 0.05f);
}

TEST(CoreGates, CoverageNamesTheFirstUndeterminedGene) {
  auto d = clean(0);
  const core::Normalisation n = norm_of(*d);
  const core::GateVerdict v =
      core::check_gates(core::Genes{}, core::kAllGenes, *d, n, core::GateLimits{});
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.first, Gate::coverage);
  EXPECT_EQ(v.detail, static_cast<uint32_t>(core::kDx2));
  // The reduced model on the same data passes.
  const core::GateVerdict r =
      core::check_gates(core::Genes{}, core::kYawGenes, *d, n, core::GateLimits{});
  EXPECT_TRUE(r.ok) << core::gate_text(r.first);
  // Too little of a turn for even the reduced model: the samples of one 45° sector only.
  static core::Dataset arc;
  arc = *d;
  arc.count = 0;
  const float inv = 1.0f / n.scale;
  for (uint32_t i = 0; i < d->count; ++i) {
    const core::Vec3f u = core::normalised(n, inv, d->samples[i]);
    if (core::coverage_cell(u.x, u.y, u.z) % 8u == 0u) arc.samples[arc.count++] = d->samples[i];
  }
  ASSERT_GT(arc.count, 300u);
  const core::GateVerdict q =
      core::check_gates(core::Genes{}, core::kYawGenes, arc, n, core::GateLimits{});
  EXPECT_FALSE(q.ok);
  EXPECT_EQ(q.first, Gate::coverage);
  EXPECT_LE(q.figures.coverage.share, 2.0f / 32.0f);
}

TEST(CoreGates, DipSpread) {
  auto d = clean(180);
  const core::Normalisation n = norm_of(*d);
  // An accelerometer stuck at one reading while the board tumbles: the dip is anything.
  for (uint32_t i = 0; i < d->count; ++i) {
    d->samples[i].acc[0] = 0;
    d->samples[i].acc[1] = 0;
    d->samples[i].acc[2] = -8192;
  }
  const core::GateVerdict v =
      core::check_gates(core::Genes{}, core::kAllGenes, *d, n, core::GateLimits{});
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.first, Gate::dip_spread);
  EXPECT_GT(v.figures.dip_spread_deg, 10.0f);
}

TEST(CoreGates, Mirror) {
  const core::GateVerdict v = gates_with(gene(core::kK00, 1.2f));
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.first, Gate::mirror);
  EXPECT_EQ(v.detail, static_cast<uint32_t>(core::kK00));
  // Every failed gate is in the mask: the gain is out of range too.
  EXPECT_NE(v.reasons & core::gate_bit(Gate::gain_range), 0u);
  EXPECT_EQ(core::check_parameters(gene(core::kK00, 1.2f), core::kAllGenes, {}).first,
            Gate::mirror);
}

TEST(CoreGates, Degenerate) {
  core::GateLimits wide;
  wide.gain_max = 0.99f;
  core::Genes g = gene(core::kK22, 0.97f);  // I - K has 0.03 on its diagonal
  core::GateVerdict v = core::check_parameters(g, core::kAllGenes, wide);
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.first, Gate::degenerate);
  EXPECT_EQ(v.detail, static_cast<uint32_t>(core::kK22));
  // A gene outside the fitted model that is not 0 is reported as if calibrated: refused.
  v = core::check_parameters(gene(core::kDx2, 0.01f), core::kYawGenes, core::GateLimits{});
  EXPECT_EQ(v.first, Gate::degenerate);
  EXPECT_EQ(v.detail, static_cast<uint32_t>(core::kDx2));
  EXPECT_TRUE(core::check_parameters(gene(core::kDx1, 0.01f), core::kYawGenes, {}).ok);
  // Every sample corrected to (nearly) one point, on data: a hard iron of 5 fields.
  auto d = clean(180);
  v = core::check_gates(gene(core::kDx0, -5.0f), core::kAllGenes, *d, norm_of(*d), wide);
  EXPECT_FALSE(v.ok);
  EXPECT_NE(v.reasons & core::gate_bit(Gate::degenerate), 0u);
}

// check_coverage is check_gates' coverage and field_radius gates alone (what the board judges
// while it collects): the same figures and the same verdict on those two, passing or failing.
TEST(CoreGates, CheckCoverageIsCheckGatesOnItsTwoGates) {
  const uint32_t judged = core::gate_bit(Gate::coverage) | core::gate_bit(Gate::field_radius);
  struct Case {
    const char* what;
    std::unique_ptr<core::Dataset> data;
    uint16_t mask;
    float dip_weight;
    float mag_scale;
  };
  ahrs::test::TiltedBoard distorted;
  Case cases[] = {
      {"whole sphere", clean(180), core::kAllGenes, 0.0f, 0.05f},
      {"whole sphere, 5 uT", clean(180), core::kAllGenes, 0.0f, 0.005f},
      {"whole sphere, 250 uT", clean(180), core::kAllGenes, 0.0f, 0.25f},
      {"level, nine genes", clean(0), core::kAllGenes, 0.0f, 0.05f},
      {"level, yaw genes", clean(0), core::kYawGenes, 0.0f, 0.05f},
      {"level, yaw genes, 5 uT", clean(0), core::kYawGenes, 0.0f, 0.005f},
      {"30 degrees, accelerometer", distorted.manoeuvre(30, 2), core::kAllGenes, 4.0f, 0.05f},
      {"30 degrees, magnitude only", distorted.manoeuvre(30, 2), core::kAllGenes, 0.0f, 0.05f},
  };
  int failing = 0, passing = 0;
  for (Case& c : cases) {
    c.data->mag_scale = c.mag_scale;
    const core::Normalisation n = norm_of(*c.data);
    const core::GateLimits lim;
    const core::GateVerdict all =
        core::check_gates(core::Genes{}, c.mask, *c.data, n, lim, c.dip_weight);
    const core::GateVerdict two =
        core::check_coverage(core::Genes{}, c.mask, *c.data, n, lim, c.dip_weight);
    SCOPED_TRACE(c.what);
    EXPECT_EQ(two.reasons, all.reasons & judged);
    EXPECT_EQ(two.reasons & ~judged, 0u);
    EXPECT_EQ(two.figures.field_radius, all.figures.field_radius);
    EXPECT_EQ(two.figures.coverage.cells, all.figures.coverage.cells);
    EXPECT_EQ(two.figures.coverage.share, all.figures.coverage.share);
    EXPECT_EQ(two.figures.coverage.det.mask, all.figures.coverage.det.mask);
    EXPECT_EQ(two.figures.coverage.det.determined, all.figures.coverage.det.determined);
    for (int i = 0; i < core::kGeneCount; ++i)
      EXPECT_EQ(two.figures.coverage.det.ratio[i], all.figures.coverage.det.ratio[i]) << i;
    if ((all.reasons & core::gate_bit(Gate::coverage)) != 0) {
      EXPECT_EQ(two.detail, all.detail);  // the first undetermined gene, coverage being first
    }
    (two.reasons != 0 ? failing : passing) += 1;
  }
  EXPECT_GT(failing, 2);  // both gates are made to fail, and to pass
  EXPECT_GT(passing, 1);
}

// The gates' identifiers and sentences are one table: every gate has its own, and an identifier
// is the protocol's name of its code, less the "_solution" the protocol adds to two of them.
TEST(CoreGates, EveryGateHasItsOwnNameAndSentence) {
  std::set<std::string> names, texts;
  for (uint8_t g = 0; g < core::kGateCount; ++g) {
    const auto gate = static_cast<core::Gate>(g);
    const std::string name = core::gate_name(gate);
    EXPECT_TRUE(names.insert(name).second) << name;
    EXPECT_TRUE(texts.insert(core::gate_text(gate)).second) << name;
    std::string wire = ahrs::protocol::error_code_name(ahrs::app::gate_code(gate));
    if (wire.ends_with("_solution")) wire.resize(wire.size() - 9);
    EXPECT_EQ(name, wire);
  }
  EXPECT_STREQ(core::gate_name(static_cast<core::Gate>(core::kGateCount)), "unknown");
}
