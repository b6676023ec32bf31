// The rays of one render for rt_overhead_bench, by kind, as the integrator traced them.
// Checked against the rays a whole rt::render traces.
#pragma once

#include <string>
#include <vector>

#include "intersector.h"
#include "ray_counters.h"
#include "scene.h"

namespace overhead {

struct Batch {
  size_t first = 0, count = 0;
};

// One call rt::render made of its intersector: closest hit or transmittance, a batch
// (intersectCoherent, transmittanceCoherent) or a single ray.
struct ReplayCall {
  bool shadow = false;
  bool coherent = false;
  uint32_t first = 0, count = 0;  // into RenderReplay::rays
};

// Every call of one whole rt::render on one thread, in its order, with rt's answers.
struct RenderReplay {
  std::vector<rt::Ray> rays;
  std::vector<ReplayCall> calls;
  // The first call of each tile (its camera batch: each coherent closest-hit call begins one),
  // then calls.size().
  std::vector<uint32_t> tiles;
  std::vector<rt::Hit> hits;           // rt's, for the closest-hit rays
  std::vector<rt::Color> transmitted;  // rt's, for the shadow rays
  size_t tileCount() const { return tiles.empty() ? 0 : tiles.size() - 1; }
};

struct RecordedRays {
  std::vector<rt::Ray> camera;           // tiles, 4×4 blocks, rows
  std::vector<rt::Ray> shadow;           // every shadow ray, in trace order
  std::vector<rt::Ray> shadowCamera;     // those from camera hits, in the render's batches
  std::vector<Batch> shadowBatches;      // into shadowCamera: one per transmittanceCoherent call
  std::vector<rt::Ray> shadowSecondary;  // those from deeper hits
  std::vector<rt::Ray> reflection, refraction;
  RenderReplay replay;  // the whole render's calls, in order
  size_t total() const {
    return camera.size() + shadow.size() + reflection.size() + refraction.size();
  }
};

struct RecordingReport {
  size_t pixels = 0, calls = 0;
  bool renderMatches = false;
  std::string renderMismatch;
  rt::RayCounters renderCounts;
  // Where the camera-hit shadow batches come from: rt::render's own transmittanceCoherent calls,
  // or (a renderer that makes none) per tile and light from the log.
  bool batchesFromRender = false;
};

// The rays of one render of `scene` through `intersector` (the header of overhead_bench.cpp says
// how).
RecordedRays recordRays(const rt::Scene& scene, const rt::Intersector& intersector,
                        RecordingReport& report);

}  // namespace overhead
