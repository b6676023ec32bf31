// The stability suite's bookkeeping: Wilson intervals against values computed by hand, the CSV.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "input_error.h"
#include "stability_report.h"

namespace st = rt::stability;

TEST(Wilson, MatchesTheClosedForm) {
  // 0 of n: [0, z²/(n + z²)]; z = 1.96 and n = 10 give 0.2775.
  const st::Interval none = st::wilson(0, 10);
  EXPECT_DOUBLE_EQ(none.lower, 0.0);
  EXPECT_NEAR(none.upper, 0.27753, 1e-5);
  // 5 of 10: centred on 0.5, [0.2366, 0.7634].
  const st::Interval half = st::wilson(5, 10);
  EXPECT_NEAR(half.lower, 0.23659, 1e-5);
  EXPECT_NEAR(half.upper, 0.76341, 1e-5);
  // 1 of 1e6: the lower bound is above 0, which is what "a weak method fails" asserts.
  EXPECT_GT(st::wilson(1, 1000000).lower, 0.0);
  EXPECT_NEAR(st::wilson(0, 1000000).upper, 3.84e-6, 1e-8);
  // No trials: nothing is known.
  EXPECT_DOUBLE_EQ(st::wilson(0, 0).upper, 1.0);
}

TEST(StabilityReport, CsvHasOneRowPerResultWithItsInterval) {
  const std::filesystem::path file = std::filesystem::temp_directory_path() /
                                     ("rt_stability_" + std::to_string(::getpid())) / "s.csv";
  st::Result a{"S1", "watertight/float", "offset=1e4", 0, 1000, 0.0, "leaks"};
  st::Result b{"S1", "moller-trumbore/float", "offset=0", 37, 1000, 1e-6, "leaks, \"cracks\""};
  st::writeCsv(file, {a, b});
  std::ifstream in(file);
  std::string header, row1, row2, extra;
  std::getline(in, header);
  std::getline(in, row1);
  std::getline(in, row2);
  EXPECT_FALSE(std::getline(in, extra));
  EXPECT_EQ(
      header,
      "case,method,parameter,failures,trials,rate,wilson_lower,wilson_upper,worst_error,note");
  EXPECT_EQ(row1.rfind("S1,watertight/float,offset=1e4,0,1000,0,0,", 0), 0u) << row1;
  EXPECT_NE(row2.find(",37,1000,0.037,"), std::string::npos) << row2;
  // quoted as CSV wants
  EXPECT_NE(row2.find("\"leaks, \"\"cracks\"\"\""), std::string::npos) << row2;
  std::filesystem::remove_all(file.parent_path());
  // Failures come first in the summary.
  const std::string text = st::summary({a, b});
  EXPECT_LT(text.find("moller-trumbore"), text.find("watertight"));
}

TEST(StabilityReport, UnknownCaseIsBadInput) {
  EXPECT_THROW(st::runSuite(st::Options{}, {"S99"}), rt::InputError);
}
