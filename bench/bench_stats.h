// Order statistics of repeated timings (median, quantile, min, max) and round-robin interleaving.
// The bench programs interleave their configurations' runs in the order forEachRotated gives.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

namespace bench {

// The median: the middle value, or the mean of the two middle ones; NaN when `v` is empty.
inline double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The q-quantile (0 ≤ q ≤ 1) by the nearest rank; NaN when `v` is empty.
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t i =
      std::min(v.size() - 1, size_t(std::ceil(q * double(v.size()))) - (q > 0 ? 1 : 0));
  return v[i];
}

inline double minOf(const std::vector<double>& v) {
  return v.empty() ? std::nan("") : *std::min_element(v.begin(), v.end());
}

inline double maxOf(const std::vector<double>& v) {
  return v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end());
}

// A percentile bootstrap interval for the median of `v`: `resamples` resamples of v's size drawn
// with replacement (a fixed seed, so a report can be reproduced from its samples), and the central
// `level` of their medians. NaN bounds when `v` is empty.
struct Interval {
  double lo = 0.0, hi = 0.0;
};

inline Interval bootstrapMedian(const std::vector<double>& v, double level = 0.95,
                                int resamples = 4000, uint64_t seed = 1) {
  if (v.empty()) return {std::nan(""), std::nan("")};
  std::mt19937_64 rng(seed);
  std::vector<double> medians(static_cast<size_t>(resamples)), draw(v.size());
  for (double& m : medians) {
    for (double& d : draw) d = v[size_t(rng() % v.size())];
    m = median(draw);
  }
  return {quantile(medians, 0.5 * (1.0 - level)), quantile(medians, 0.5 * (1.0 + level))};
}

// What a CSV row gives of a configuration's repetitions.
struct Summary {
  double median = 0.0, min = 0.0, max = 0.0;
};

inline Summary summarize(const std::vector<double>& v) { return {median(v), minOf(v), maxOf(v)}; }

// One repetition of interleaved runs: `run(item)` on every item once, starting at item `rep` (mod
// the count) and wrapping round, so that from one repetition to the next every configuration takes
// its turn first and machine noise falls on all of them alike.
template <class T, class Fn>
void forEachRotated(std::vector<T>& items, size_t rep, Fn&& run) {
  const size_t n = items.size();
  for (size_t k = 0; k < n; ++k) run(items[(k + rep) % n]);
}

// `reps` repetitions of forEachRotated, repetition r starting at item r; `done(r)` after each.
template <class T, class Fn, class Done>
void interleave(std::vector<T>& items, int reps, Fn&& run, Done&& done) {
  for (int rep = 0; rep < reps; ++rep) {
    forEachRotated(items, size_t(rep), run);
    done(rep);
  }
}

template <class T, class Fn>
void interleave(std::vector<T>& items, int reps, Fn&& run) {
  interleave(items, reps, run, [](int) {});
}

}  // namespace bench
