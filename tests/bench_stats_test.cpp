// The bench's order statistics (bench/bench_stats.h): the bootstrap interval every ratio in the
// results carries.
#include "bench_stats.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace {

TEST(BenchStats, MedianAndQuantileByRank) {
  EXPECT_EQ(bench::median({3.0, 1.0, 2.0}), 2.0);
  EXPECT_EQ(bench::median({4.0, 1.0, 2.0, 3.0}), 2.5);
  EXPECT_TRUE(std::isnan(bench::median({})));
  EXPECT_EQ(bench::quantile({5.0, 1.0, 4.0, 2.0, 3.0}, 0.0), 1.0);
  EXPECT_EQ(bench::quantile({5.0, 1.0, 4.0, 2.0, 3.0}, 1.0), 5.0);
}

TEST(BenchStats, BootstrapIntervalHoldsTheMedianWithinTheSamples) {
  const std::vector<double> v = {0.81, 0.84, 0.79, 0.90, 0.83, 0.86, 0.80, 0.85, 0.82, 0.88};
  const bench::Interval ci = bench::bootstrapMedian(v);
  EXPECT_LE(ci.lo, bench::median(v));
  EXPECT_GE(ci.hi, bench::median(v));
  EXPECT_GE(ci.lo, 0.79);
  EXPECT_LE(ci.hi, 0.90);
  EXPECT_LT(ci.lo, ci.hi);
  // A fixed seed: a report can be reproduced from its samples.
  const bench::Interval again = bench::bootstrapMedian(v);
  EXPECT_EQ(ci.lo, again.lo);
  EXPECT_EQ(ci.hi, again.hi);
}

TEST(BenchStats, BootstrapIntervalOfEqualSamplesIsThePoint) {
  const bench::Interval ci = bench::bootstrapMedian(std::vector<double>(10, 0.5));
  EXPECT_EQ(ci.lo, 0.5);
  EXPECT_EQ(ci.hi, 0.5);
  const bench::Interval none = bench::bootstrapMedian({});
  EXPECT_TRUE(std::isnan(none.lo) && std::isnan(none.hi));
}

// How often the `level` interval of 15 draws from a standard normal distribution holds its median,
// 0, over `trials` sets.
double coverage(double level, int trials, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  int covered = 0;
  for (int k = 0; k < trials; ++k) {
    std::vector<double> v(15);
    for (double& x : v) x = normal(rng);
    const bench::Interval ci = bench::bootstrapMedian(v, level, 1000, uint64_t(k) + 1);
    covered += int(ci.lo <= 0.0 && 0.0 <= ci.hi);
  }
  return double(covered) / trials;
}

// The 95% interval holds the true median about 95% of the time. The percentile bootstrap of a
// median from 15 samples is known to be somewhat off at this size, so the bounds are wide; an
// interval that ignored the level, or the samples, would fall outside them.
TEST(BenchStats, BootstrapIntervalCoversTheTrueMedianAboutAsOftenAsItSays) {
  std::mt19937_64 rng(7);
  const double rate95 = coverage(0.95, 300, rng);
  EXPECT_GT(rate95, 0.88);
  EXPECT_LT(rate95, 0.995);
  EXPECT_LT(coverage(0.5, 300, rng), 0.75);  // a 50% interval covers far less often
}

}  // namespace
