// The stability suite's shared vocabulary: each case runs its trials for every method it applies
// to and reports failures per (case, method, parameter), with the 95% Wilson interval.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rt::stability {

struct Options {
  bool quick = false;  // fewer trials (ctest): rates stay meaningful, intervals wider
  uint64_t seed = 1;   // every generator is seeded from this: results are reproducible
};

struct Result {
  std::string caseId;     // "S1" … "S13"
  std::string method;     // e.g. "watertight/float", "embree-robust", "stable"
  std::string parameter;  // e.g. "offset=1e4", "D/r=1e5"
  uint64_t failures = 0;
  uint64_t trials = 0;
  double worstError = 0;  // the case's own error measure (relative t error, pixel difference, …)
  std::string note;       // what a failure means for this case, in a few words
};

// The 95% Wilson score interval for failures out of trials (z = 1.96).
struct Interval {
  double lower = 0, upper = 1;
};
Interval wilson(uint64_t failures, uint64_t trials);

using CaseFunction = std::vector<Result> (*)(const Options&);

struct Case {
  const char* id;
  const char* title;
  CaseFunction run;
};

// Every case, in order (stability_cases.cpp).
const std::vector<Case>& allCases();

}  // namespace rt::stability
