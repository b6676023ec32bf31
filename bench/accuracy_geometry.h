// The triangle configurations of rt_accuracy_bench's study (a): shared edges, closed fans, interior
// hits. They are laid out in lattices of cells (accuracy_geometry.cpp says how).
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "accuracy.h"
#include "scene.h"

namespace accuracy {

inline constexpr int kLatticeSide = 8;  // 8×8×8 cells per Embree scene
inline constexpr int kCells = kLatticeSide * kLatticeSide * kLatticeSide;
inline constexpr double kOffsets[] = {0.0, 1e2, 1e4, 1e5};

struct RayF {
  vec3 o, d;
};

// One lattice of configurations: triangles (3 vertices each, trisPerConfig per configuration),
// rays, and which configuration each ray belongs to. Float data as the float tests and Embree
// see it, and its exact double widening for the double tests and the reference.
struct Batch {
  double offset = 0.0;
  int trisPerConfig = 0;
  std::vector<vec3> verts;
  std::vector<dvec3> vertsD;
  std::vector<RayF> rays;
  std::vector<dvec3> raysO, raysD;
  std::vector<uint32_t> rayConfig;
  uint64_t notExact = 0;  // rays whose o + d is not exactly the target (checked in double)

  // The rays of configuration `cell`.
  void addRays(const std::vector<RayF>& cellRays, int cell);
  // Fills the double widenings once every configuration is in.
  void finish();
  // For rays aimed at a target: sets notExact, checked in double where a float sum is exact.
  void countNotExact();
};

// Quads of two triangles sharing an edge; raysPerConfig rays each aimed at points on that edge.
Batch makeEdgeBatch(std::mt19937_64& rng, double offset, int raysPerConfig);
// Closed fans of n triangles around an apex; raysPerConfig rays each aimed exactly at the apex.
Batch makeFanBatch(std::mt19937_64& rng, double offset, int n, int raysPerConfig);
// One well-shaped triangle per cell at offset 0, and rays at its interior: ordinary hits.
Batch makeInteriorBatch(std::mt19937_64& rng, int raysPerConfig);

// The scene Embree sees for a batch: one mesh of all its triangles, nothing shared by index.
rt::Scene sceneOf(const Batch& b);

}  // namespace accuracy
