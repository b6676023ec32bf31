// Running the stability suite and writing what it found: stability.csv, one row per case ×
// method × parameter with failures, trials, the 95% Wilson interval and the worst error.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "stability_case.h"

namespace rt::stability {

// Runs the cases whose ids are in `only` (all when empty), printing one line per case. Throws
// InputError for an unknown id, std::runtime_error for a case that reports no row or a row
// without trials (a broken generator, whose rates would mean nothing).
std::vector<Result> runSuite(const Options& options, const std::vector<std::string>& only);

// Writes the CSV atomically (a temporary file, then rename).
void writeCsv(const std::filesystem::path& file, const std::vector<Result>& results);

// "S1 watertight/float offset=1e4: 0 of 262144 (95% ≤ 1.5e-05)" lines, failures first.
std::string summary(const std::vector<Result>& results);

}  // namespace rt::stability
