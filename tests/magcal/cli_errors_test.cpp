// Every bad-input case through the real magcal binary: exit code, exactly one line on stderr
// naming the file, the line and the problem, and nothing on stdout.
#include <gtest/gtest.h>

#include <string>

#include "ahrs/core/status.hpp"
#include "run_magcal.hpp"

namespace {

using magcal_test::data_dir;
using magcal_test::run_magcal;
using magcal_test::scratch;

// Runs magcal fit on a file of tests/data/magcal and checks the one-line error.
void expect_fit_error(const std::string& file, const std::string& where_and_what) {
  const std::string path = (data_dir() / file).string();
  const magcal_test::Run r = run_magcal({"fit", path});
  EXPECT_EQ(r.code, 1) << file;
  EXPECT_EQ(r.out, "") << file;
  EXPECT_EQ(r.err.rfind("magcal: " + path + where_and_what, 0), 0u) << file << ": " << r.err;
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "more than one line: " << r.err;
}

TEST(MagcalErrors, MissingFile) {
  expect_fit_error("nosuch.csv", ": cannot open: No such file or directory");
}

TEST(MagcalErrors, EmptyFile) { expect_fit_error("empty.csv", ":1: file is empty"); }

TEST(MagcalErrors, NoHeader) {
  expect_fit_error("no_header.csv", ":1: no header line naming mx, my and mz");
}

TEST(MagcalErrors, MissingColumn) {
  expect_fit_error("missing_column.csv", ":1: header lacks column 'my'");
}

TEST(MagcalErrors, MissingField) {
  expect_fit_error("missing_field.csv", ":4: missing field mz");
}

TEST(MagcalErrors, NonNumeric) {
  expect_fit_error("non_numeric.csv", ":6: field my: 'abc' is not a number");
}

TEST(MagcalErrors, NonFinite) {
  expect_fit_error("non_finite.csv", ":9: field mz: 'nan' is not a finite number");
}

TEST(MagcalErrors, FewerThanNineSamples) {
  expect_fit_error("few_samples.csv", ":3-10: only 8 usable samples; at least 9 are needed");
}

TEST(MagcalErrors, IdenticalSamples) {
  expect_fit_error("identical.csv", ":2-21: all 20 samples are (nearly) identical");
}

TEST(MagcalErrors, CoplanarSamples) {
  expect_fit_error("coplanar.csv", std::string(":2-31: ") +
                                       ahrs::core::status_text(ahrs::core::Status::degenerate_data));
}

TEST(MagcalErrors, StandardInputIsNamed) {
  const magcal_test::Run r = run_magcal({"fit", "-"}, (data_dir() / "non_numeric.csv").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "magcal: <stdin>:6: field my: 'abc' is not a number\n");
}

TEST(MagcalErrors, DegenerateResultIsAFailureNotASuccess) {
  // Noise of 0.6 field units: collapsing every sample onto one unit vector fits better than the
  // field's sphere, and the core's guard must reject that result.
  const std::string csv = (scratch() / "noisy.csv").string();
  ASSERT_EQ(run_magcal({"simulate", "--noise", "0.6", "--out", csv}).code, 0);
  const magcal_test::Run r = run_magcal({"fit", csv});
  EXPECT_EQ(r.code, 3);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err.rfind("magcal: " + csv + ": method ga: degenerate_solution: ", 0), 0u) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1);
}

TEST(MagcalErrors, UsageErrorsAreOneLineWithExitCode2) {
  const std::string good = (data_dir() / "coplanar.csv").string();
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const Case cases[] = {
      {{"fit", "--method", "nosuch", good}, "magcal: fit: unknown method 'nosuch' (known: ga"},
      {{"fit", "--preset", "fast", good}, "magcal: --preset: "},
      {{"fit", "--population", "3", good}, "magcal: --population: "},
      {{"fit", "--subset", "1000", good}, "magcal: --subset: "},
      {{"fit", "--field", "-1", good}, "magcal: --field: "},
      {{"fit"}, "magcal: FILE is required"},
      {{}, "magcal: A subcommand is required"},
      {{"calibrate"}, "magcal: "},
      {{"simulate", "--K", "1,2"}, "magcal: --K: "},
      {{"simulate", "--K", "-1.5,0,0,0,0,0"}, "magcal: simulate: invalid settings"},
      {{"simulate", "--samples", "0"}, "magcal: --samples: "},
  };
  for (const Case& c : cases) {
    const magcal_test::Run r = run_magcal(c.args);
    EXPECT_EQ(r.code, 2) << c.message;
    EXPECT_EQ(r.out, "") << c.message;
    EXPECT_EQ(r.err.rfind(c.message, 0), 0u) << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  }
}

TEST(MagcalErrors, UnwritableOutputsLeaveStdoutEmpty) {
  const magcal_test::Run out = run_magcal({"simulate", "--out", "/nonexistent/dir/s.csv"});
  EXPECT_EQ(out.code, 1);
  EXPECT_EQ(out.out, "");
  EXPECT_EQ(out.err, "magcal: /nonexistent/dir/s.csv: cannot write: No such file or directory\n");
  // The truth file is written before the CSV reaches stdout: no partial result either way.
  const magcal_test::Run truth = run_magcal({"simulate", "--truth", "/nonexistent/dir/t.json"});
  EXPECT_EQ(truth.code, 1);
  EXPECT_EQ(truth.out, "");
  EXPECT_EQ(truth.err, "magcal: /nonexistent/dir/t.json: cannot write: No such file or directory\n");
}

TEST(MagcalHelp, EverySubcommandHasHelp) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--help"}, {"simulate", "--help"}, {"fit", "--help"}}) {
    const magcal_test::Run r = run_magcal(args);
    EXPECT_EQ(r.code, 0);
    EXPECT_EQ(r.err, "");
    EXPECT_NE(r.out.find("Usage:"), std::string::npos) << r.out;
    if (args.size() == 2) {
      EXPECT_NE(r.out.find(args[0]), std::string::npos);
    }
  }
  EXPECT_NE(run_magcal({"fit", "--help"}).out.find("--generations"), std::string::npos);
  EXPECT_NE(run_magcal({"simulate", "--help"}).out.find("--field-scale"), std::string::npos);
}

}  // namespace
