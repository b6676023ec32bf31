// Ray batches from outside the renderer (rt.Intersector in Python, bench/intersect_bench.cpp):
// closest hits written as structure-of-arrays, in the names Open3D's RaycastingScene uses.
#pragma once

#include <cstdint>
#include <span>

#include "intersector.h"
#include "ray.h"
#include "scene.h"

namespace rt {

inline constexpr uint32_t kNoId = 0xffffffffu;  // geometry and primitive of a miss

// Where a batch's answers go, one entry per ray (uv two floats, normal three).
struct BatchHits {
  float* t;             // +inf for a miss
  uint32_t* geometry;   // the object's index in the scene file (SurfaceInteraction::objectId)
  uint32_t* primitive;  // Hit::prim
  float* uv;            // Hit::u, Hit::v: barycentrics of vertices 1 and 2 for triangles
  float* normal;        // unit geometric normal (SurfaceInteraction::ng); 0 for a miss
};

// Traces rays[i] and writes entry `first + i` of `out`; `shift` (or null) adds shift[i] to the
// hit's t (a tnear the caller moved the origin by). `coherent`: in batches of 16, as the
// renderer traces camera rays (intersectCoherent), else one by one. One thread; callers split.
void intersectBatch(const Scene& scene, const Intersector& intersector, std::span<const Ray> rays,
                    size_t first, const float* shift, const BatchHits& out, bool coherent);

}  // namespace rt
