// magcal fit --method ga|rls|lm through the real binary: every method prints the same standard
// fields as ga, in the same order and of the same JSON types; rls and lm only add their own.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace {

using nlohmann::ordered_json;
namespace fs = std::filesystem;

struct Output {
  int code = -1;
  std::string out, err;
};

// A fresh directory per test process, removed when the process ends.
const fs::path& scratch() {
  struct Dir {
    fs::path path = fs::temp_directory_path() /
                    ("estimators_magcal_" + std::to_string(static_cast<long>(getpid())));
    Dir() { fs::create_directories(path); }
    ~Dir() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  };
  static const Dir dir;
  return dir.path;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs magcal with arguments (none contains a quote or a shell metacharacter).
Output magcal(const std::string& args) {
  const fs::path err = scratch() / "stderr";
  const std::string cmd = std::string("'") + MAGCAL_BIN + "' " + args + " 2>'" + err.string() + "'";
  Output o;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return o;
  std::array<char, 4096> buf;
  for (size_t n; (n = fread(buf.data(), 1, buf.size(), p)) > 0;) o.out.append(buf.data(), n);
  const int status = pclose(p);
  o.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  o.err = slurp(err);
  return o;
}

// The paper's data, in µT-like raw units, from the real simulator.
const fs::path& paper_csv() {
  static const fs::path csv = [] {
    const fs::path p = scratch() / "paper.csv";
    const Output o = magcal("simulate --seed 3 --field-scale 48 --out '" + p.string() + "'");
    EXPECT_EQ(o.code, 0) << o.err;
    return p;
  }();
  return csv;
}

ordered_json fit(const std::string& method) {
  const Output o = magcal("fit --method " + method + " '" + paper_csv().string() + "'");
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(o.err, "");
  return ordered_json::parse(o.out);
}

// The standard fields of a result (daemon/hostcal/result.hpp), in their order.
const std::vector<std::string> kStandard = {
    "method",  "status",        "solution",    "normalisation", "bias", "K", "fitness",
    "samples", "input_samples", "generations", "seed",          "elapsed_ms"};

// Same keys (recursively for objects), same JSON types.
void expect_same_shape(const ordered_json& want, const ordered_json& got, const std::string& at) {
  ASSERT_EQ(want.type(), got.type()) << at;
  if (!want.is_object()) {
    if (want.is_array()) {
      EXPECT_EQ(want.size(), got.size()) << at;
    }
    return;
  }
  for (const auto& [key, value] : want.items()) {
    ASSERT_TRUE(got.contains(key)) << at << "." << key << " missing";
    expect_same_shape(value, got[key], at + "." + key);
  }
}

class EstimatorsInMagcal : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ga_ = new ordered_json(fit("ga"));
    rls_ = new ordered_json(fit("rls"));
    lm_ = new ordered_json(fit("lm"));
  }
  static void TearDownTestSuite() {
    delete ga_;
    delete rls_;
    delete lm_;
  }
  static ordered_json *ga_, *rls_, *lm_;
};
ordered_json *EstimatorsInMagcal::ga_, *EstimatorsInMagcal::rls_, *EstimatorsInMagcal::lm_;

TEST_F(EstimatorsInMagcal, GaPrintsTheStandardFieldsFirstInOrder) {
  std::vector<std::string> keys;
  for (const auto& [key, value] : ga_->items()) keys.push_back(key);
  ASSERT_GE(keys.size(), kStandard.size());
  EXPECT_EQ(std::vector<std::string>(keys.begin(), keys.begin() + kStandard.size()), kStandard);
}

TEST_F(EstimatorsInMagcal, RlsAndLmKeepEveryStandardFieldNameOrderAndType) {
  for (const ordered_json* j : {rls_, lm_}) {
    std::vector<std::string> keys;
    for (const auto& [key, value] : j->items()) keys.push_back(key);
    ASSERT_GE(keys.size(), kStandard.size());
    EXPECT_EQ(std::vector<std::string>(keys.begin(), keys.begin() + kStandard.size()), kStandard);
    for (const std::string& k : kStandard) expect_same_shape((*ga_)[k], (*j)[k], k);
    EXPECT_EQ((*j)["status"], "ok");
  }
  EXPECT_EQ((*rls_)["method"], "rls");
  EXPECT_EQ((*lm_)["method"], "lm");
}

TEST_F(EstimatorsInMagcal, MethodSpecificFieldsAreAdded) {
  EXPECT_EQ((*rls_)["misalignment"], "not estimated (6-coefficient model)");
  EXPECT_EQ((*rls_)["coefficients"].size(), 6u);
  EXPECT_EQ((*rls_)["iterations"], 4096);  // one RLS update per sample
  EXPECT_EQ((*lm_)["start"], "ellipsoid fit");
  EXPECT_EQ((*lm_)["std_error"].size(), 9u);
  EXPECT_TRUE((*lm_).contains("termination"));
  // rls has no misalignment: K's entries below the diagonal are zero in input units too.
  for (auto [i, k] : {std::pair{1, 0}, {2, 0}, {2, 1}}) EXPECT_EQ((*rls_)["K"][i][k], 0.0);
}

// All three reach the paper's correction. With a 48 µT field, D = 48·(1.2·X̂ + 0.5) + δ, so
// X̂ = D/57.6 - 5/12: bias 5/12 (the corrected field is in units of the field) and
// 1 - k_ii = 1/57.6. The estimators get the same normalised samples as the GA and share its
// conversion to input units, so a slip in either would show here.
TEST_F(EstimatorsInMagcal, AllThreeFindThePapersCorrection) {
  for (const ordered_json* j : {ga_, rls_, lm_}) {
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR((*j)["bias"][i].get<double>(), 5.0 / 12.0, 0.01) << (*j)["method"];
      EXPECT_NEAR(1.0 - (*j)["K"][i][i].get<double>(), 1.0 / 57.6, 0.01 / 48.0) << (*j)["method"];
    }
    EXPECT_LT((*j)["fitness"]["mean_abs"].get<double>(), 0.02) << (*j)["method"];
  }
}

// Samples on a hyperboloid (-x² + y² + z² = 1, 2000 counts): the sphere fit still normalises
// them, but no ellipsoid fits. rls's conversion takes a negative root and lm collapses I - K:
// both must end as a calibration failure (exit 3) with one line naming the method.
TEST(EstimatorsInMagcalErrors, FailedEstimatorIsExitThreeWithOneLine) {
  const fs::path csv = scratch() / "hyperboloid.csv";
  {
    std::ofstream out(csv);
    out << "mx,my,mz\n";
    for (int i = 0; i < 20; ++i)
      for (int k = 0; k < 30; ++k) {
        const double t = -1.0 + 2.0 * i / 19, a = 6.283185307179586 * k / 30;
        out << std::lround(2000 * std::sinh(t)) << ',' << std::lround(2000 * std::cosh(t) * std::cos(a))
            << ',' << std::lround(2000 * std::cosh(t) * std::sin(a)) << '\n';
      }
  }
  for (const char* method : {"lm", "rls"}) {
    const Output o = magcal(std::string("fit --method ") + method + " '" + csv.string() + "'");
    EXPECT_EQ(o.code, 3) << method << ": " << o.err;
    EXPECT_EQ(o.out, "");
    EXPECT_NE(o.err.find(std::string("method ") + method + ": "), std::string::npos) << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
  }
}

}  // namespace
