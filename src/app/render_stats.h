// The figures a render reports: one human line, and JSON for --stats.
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "distributed_render.h"
#include "intersector.h"
#include "ray_counters.h"
#include "renderer.h"
#include "scene.h"

namespace rt {

struct RenderStats {
  int width = 0, height = 0;
  RayCounters rays;
  double loadSeconds = 0, buildSeconds = 0, renderSeconds = 0;
  // ("spheres", count) per kind of shape_kinds.h
  std::vector<std::pair<const char*, size_t>> analyticShapes;
  size_t planes = 0, meshes = 0, triangles = 0, lights = 0;
  // mesh instances; triangles stored (an instanced mesh once)
  size_t instances = 0, storedTriangles = 0;
  uint64_t accelerationBytes = 0;  // what Embree holds for the built scene (0 for naive)
  uint64_t peakRssBytes = 0;       // the process's peak resident memory at the end
  std::string backend = "embree";
  uint64_t primitiveTests = 0;  // ray–primitive tests, counted by the naive backend
  // Start-up, in seconds since the process started (process_clock.h; the kernel's 10 ms ticks):
  // when the render command began, the scene was loaded, the BVH built, the first tile finished
  // and the images were written. firstTileUnix: the first tile's wall-clock time, for a launcher
  // that timed the process's start more finely.
  // A distributed render's ranks (distributed_render.h), rank 0 first; empty otherwise.
  std::vector<RankFigures> ranks;
  double atCommand = -1, atLoaded = -1, atBuilt = -1, atFirstTile = -1, atWritten = -1,
         firstTileUnix = 0;

  // The scene's counts and the render's figures; the backend's own report.
  void describe(const Scene& scene, const RenderResult& result);
  void describe(const IntersectorStats& backendStats);

  double mraysPerSecond() const {
    return renderSeconds > 0 ? double(rays.traced()) / renderSeconds * 1e-6 : 0.0;
  }
  std::string line() const;
  std::string json() const;
};

}  // namespace rt
