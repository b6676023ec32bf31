// `rt stability`: run the numerical stability suite and write stability.csv.
#pragma once

#include <filesystem>
#include <string>

namespace rt {

struct StabilityCommand {
  bool quick = false;               // fewer trials (for ctest)
  std::filesystem::path out = ".";  // the folder for stability.csv
  std::string cases;                // comma-separated case ids; empty: every case
};

// Runs the chosen cases and writes the CSV. Exit status 0; throws InputError for an unknown case
// and std::runtime_error when a case runs no trial or the CSV cannot be written.
int runStability(const StabilityCommand& command);

}  // namespace rt
