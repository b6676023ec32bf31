// What the files of rt_overhead_bench share: its options and the packet and tile sizes it traces
// in.
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace overhead {

inline constexpr float kInf = std::numeric_limits<float>::infinity();
inline constexpr int kTileSide = 16, kBlockSide = 4;
inline constexpr size_t kLanes = 16;
inline constexpr size_t kChunkRays = 256;  // a tile's camera rays
// The ceiling's configuration (kind "all", side "bare"): overhead_ceiling.h.
inline constexpr const char* kCeilingQuery = "ceiling: the render's calls replayed";

struct Options {
  std::string scene = RT_SOURCE_DIR "/scenes/whitted.json";
  std::string out = RT_SOURCE_DIR "/bench/results/overhead.csv";
  std::string md;  // default: beside out, .md
  int reps = 10;
  double minSeconds = 0.3;
  std::vector<int> threads = {1, 2};
  std::string only;  // run only configurations whose label contains this (for profiling)
};

}  // namespace overhead
