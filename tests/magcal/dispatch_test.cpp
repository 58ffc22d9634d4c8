// magcal's method table and the shared path every method's result goes through: the core's
// mirror and degeneracy guards, errors, the fitness and the report.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "ahrs/hostcal/dataset.hpp"
#include "methods.hpp"

namespace {

using namespace ahrs::magcal;
namespace core = ahrs::core;
namespace hostcal = ahrs::hostcal;

// A unit sphere of integer counts (radius 2000) and everything a method receives.
struct Prepared {
  std::unique_ptr<core::Dataset> data = std::make_unique<core::Dataset>();
  hostcal::Recording rec;
  hostcal::DatasetInfo info;
  core::Normalisation norm{};
  std::vector<hostcal::Vec3d> normalised;
  FitOptions options;

  Prepared() {
    rec.source = "sphere.csv";
    const int n = 500;
    for (int k = 0; k < n; ++k) {
      const double z = 1.0 - 2.0 * (k + 0.5) / n, rho = std::sqrt(1.0 - z * z);
      const double a = 2.399963229728653 * k;
      rec.mag.push_back({std::round(2000 * rho * std::cos(a)), std::round(2000 * rho * std::sin(a)),
                         std::round(2000 * z)});
      rec.line.push_back(static_cast<uint32_t>(k + 2));
    }
    info = hostcal::to_dataset(rec, *data);
    norm = hostcal::normalise(*data, info, std::nullopt, rec);
    normalised = hostcal::normalised_samples(*data, norm);
  }
  MethodInput input() const { return MethodInput{*data, norm, normalised, options}; }
};

MethodResult returns_genes(const hostcal::GeneVector& g) {
  MethodResult r;
  r.genes = g;
  r.extra = {{"iterations", 3}};
  return r;
}

// Runs m and returns the message of its Fault::failed error ("" when it did not fail that way), so
// that each case checks which guard refused, not only that something did.
std::string failure_of(const Method& m, const MethodInput& in, const hostcal::DatasetInfo& info,
                       const std::string& source) {
  try {
    run_method(m, in, info, source);
  } catch (const ahrs::Error& e) {
    if (e.fault() == ahrs::Fault::failed) return e.what();
    throw;
  }
  return "";
}

TEST(MagcalMethods, TableFindsGaAndRejectsUnknownNames) {
  ASSERT_NE(find_method("ga"), nullptr);
  EXPECT_EQ(find_method("ga")->name, "ga");
  EXPECT_EQ(find_method("GA"), nullptr);
  EXPECT_EQ(find_method(""), nullptr);
  EXPECT_EQ(find_method("nosuch"), nullptr);
  EXPECT_EQ(method_names().rfind("ga", 0), 0u);
  for (const Method& m : methods()) EXPECT_EQ(find_method(m.name), &m);
}

TEST(MagcalMethods, IdentityOnAUnitSphereIsReportedWithFitness) {
  const Prepared p;
  const Method m{"identity", "test", [](const MethodInput&) { return returns_genes({}); }};
  const hostcal::FitReport r = run_method(m, p.input(), p.info, p.rec.source);
  EXPECT_EQ(r.method, "identity");
  EXPECT_EQ(r.samples, 500u);
  EXPECT_EQ(r.extra["iterations"], 3);
  EXPECT_LT(r.fitness.rms, 1e-3);  // integer rounding of a 2000-count sphere
  EXPECT_GE(r.elapsed_ms, 0.0);
  const auto j = hostcal::fit_result_json(r);
  EXPECT_EQ(j["method"], "identity");
  EXPECT_EQ(j["iterations"], 3);
}

TEST(MagcalMethods, MirrorSolutionIsAFailure) {
  const Prepared p;
  // k00 = 2: the first diagonal element of I - K is -1, the x axis reversed.
  const Method m{"mirror", "test", [](const MethodInput&) {
                   return returns_genes({0, 0, 0, 2.0, 0, 0, 0, 0, 0});
                 }};
  try {
    run_method(m, p.input(), p.info, p.rec.source);
    FAIL() << "mirror accepted";
  } catch (const ahrs::Error& e) {
    EXPECT_EQ(e.fault(), ahrs::Fault::failed);
    EXPECT_EQ(std::string(e.what()).rfind("sphere.csv: method mirror: mirror_solution: ", 0), 0u)
        << e.what();
  }
}

TEST(MagcalMethods, DegenerateSolutionIsAFailure) {
  const Prepared p;
  // I - K = 0.01·I with a unit bias: every sample lands near one unit vector.
  const Method m{"collapse", "test", [](const MethodInput&) {
                   return returns_genes({1.0, 0, 0, 0.99, 0, 0.99, 0, 0, 0.99});
                 }};
  const std::string why = failure_of(m, p.input(), p.info, p.rec.source);
  EXPECT_EQ(why.rfind("sphere.csv: method collapse: degenerate_solution: ", 0), 0u) << why;
}

TEST(MagcalMethods, MethodErrorsAndNonFiniteGenesAreFailures) {
  const Prepared p;
  const Method err{"err", "test", [](const MethodInput&) {
                     MethodResult r;
                     r.error = ahrs::Error(ahrs::Fault::failed, "did not converge");
                     return r;
                   }};
  try {
    run_method(err, p.input(), p.info, p.rec.source);
    FAIL() << "error accepted";
  } catch (const ahrs::Error& e) {
    EXPECT_EQ(e.fault(), ahrs::Fault::failed);
    EXPECT_EQ(std::string(e.what()), "sphere.csv: method err: did not converge");
  }
  const Method nan{"nan", "test", [](const MethodInput&) {
                     return returns_genes({NAN, 0, 0, 0, 0, 0, 0, 0, 0});
                   }};
  const std::string why = failure_of(nan, p.input(), p.info, p.rec.source);
  EXPECT_EQ(why.rfind("sphere.csv: method nan: not_finite: ", 0), 0u) << why;
}

TEST(MagcalMethods, EstimatorResultsAdaptWithOneCall) {
  // Any type shaped like ahrs::est::Fit.
  struct FakeFit : ahrs::Failable {
    std::array<double, 9> genes{1, 2, 3, 4, 5, 6, 7, 8, 9};
    int iterations = 12;
    nlohmann::json extra = {{"model", "six coefficients"}};
  } f;
  const MethodResult r = from_estimator(f);
  EXPECT_EQ(r.why(), "");
  f.error = ahrs::Error(ahrs::Fault::failed, "diverged");
  EXPECT_EQ(from_estimator(f).why(), "diverged");
  EXPECT_EQ(r.genes[8], 9.0);
  EXPECT_EQ(r.extra["iterations"], 12);
  EXPECT_EQ(r.extra["model"], "six coefficients");
}

TEST(MagcalMethods, GaOnTheSphereFindsTheIdentity) {
  Prepared p;
  p.options.generations = 1500;
  const hostcal::FitReport r = run_method(*find_method("ga"), p.input(), p.info, p.rec.source);
  for (double g : r.genes) EXPECT_NEAR(g, 0.0, 0.01);
  EXPECT_EQ(r.generations, 1500u);
  EXPECT_EQ(r.extra["subset"], 64);
  // Settings outside the core's ranges are the method's error, not a crash.
  p.options.population = 65;
  const std::string why = failure_of(*find_method("ga"), p.input(), p.info, p.rec.source);
  EXPECT_EQ(why.rfind("sphere.csv: method ga: ", 0), 0u) << why;
  EXPECT_NE(why.find("population"), std::string::npos) << why;
}

}  // namespace
