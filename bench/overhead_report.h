// Writing rt_overhead_bench's results: the CSV of every configuration and the markdown report.
#pragma once

#include <string>
#include <vector>

#include "bench_report.h"
#include "overhead.h"
#include "overhead_record.h"
#include "overhead_runs.h"
#include "scene.h"

namespace overhead {

// One row per configuration and thread count, also printed.
void writeCsv(const Options& opt, const std::vector<Config>& configs);

// What the markdown report says besides the rates.
struct ReportContext {
  const rt::Scene& scene;
  const RecordedRays& rays;
  const RecordingReport& rec;
  size_t packets = 0;  // the 16-wide packets rt cuts the camera-hit shadow batches into
  double fill = 0.0;   // rays per such packet
  std::string loadBefore;
  bench::Clock::time_point start;  // of the whole run
  std::vector<std::string> checks;
};

// FILE.md: rates per kind, the whole render against the bare mix, the same by CPU time, the checks;
// every figure from this run. Returns the run's seconds.
double writeMarkdown(const Options& opt, const std::vector<Config>& configs,
                     const ReportContext& context);

}  // namespace overhead
