// Rays and the hits an intersector reports.
#pragma once

#include <algorithm>
#include <bit>
#include <cstdint>
#include <limits>

#include <glm/vec3.hpp>

#include "ray_range.h"
#include "scene.h"

namespace rt {

struct Ray {
  glm::vec3 origin{0.0f};
  glm::vec3 direction{0, 0, -1};  // need not be unit length; t is measured in its units
  float tMax = std::numeric_limits<float>::infinity();
};

// Whether every backend takes the ray (ray_range.h): its origin and direction within
// ±kMaxRayComponent (so finite), the direction non-zero, tMax not NaN and not negative (∞ allowed).
// The one check of a ray's numbers, made where rays are built (render/camera.h, spawn_ray.h).
inline bool isTraceable(const Ray& ray) {
  // On the bits: |x| <= kMaxRayComponent is |x|'s bits <= the bound's (NaN's and ∞'s are above
  // it), so one integer maximum over the six components decides the range, branch-free.
  const auto magnitude = [](float x) { return std::bit_cast<uint32_t>(x) & 0x7fffffffu; };
  const glm::vec3 &o = ray.origin, &d = ray.direction;
  const uint32_t dx = magnitude(d.x), dy = magnitude(d.y), dz = magnitude(d.z);
  const uint32_t largest = std::max({magnitude(o.x), magnitude(o.y), magnitude(o.z), dx, dy, dz});
  return largest <= std::bit_cast<uint32_t>(kMaxRayComponent) && (dx | dy | dz) != 0 &&
         ray.tMax >= 0.0f;
}

// What a ray that would not be traceable becomes: the empty segment t in (0, 0) from the scene's
// origin, which every backend answers as a miss (a shadow ray reaches its light, a reflected or
// refracted ray sees the background), the same whatever order rays are traced in.
inline Ray traceableOrDropped(const Ray& ray) {
  return isTraceable(ray) ? ray : Ray{glm::vec3(0.0f), glm::vec3(0, 0, 1), 0.0f};
}

inline constexpr uint32_t kNoInstance = ~0u;

// What a backend found: enough to rebuild the surface point from the scene (surface_interaction.h).
struct Hit {
  float t = std::numeric_limits<float>::infinity();
  ShapeKind kind = ShapeKind::None;
  uint32_t shape = 0;  // index into the Scene's vector of that kind (meshes for triangles)
  uint32_t prim = 0;   // triangle index within the mesh; the part (cap, face) of an analytic shape
  float u = 0, v = 0;  // barycentrics of vertices 1 and 2 for triangles
  uint32_t instance = kNoInstance;  // triangles of an instanced mesh: index into Scene::instances
  // Baked triangles: the geometric normal as the backend found it (world space, unnormalised,
  // either sign), or 0 where it reports none; --eye-light shades with it instead of the scene.
  glm::vec3 ng{0.0f};

  bool found() const { return kind != ShapeKind::None; }
};

}  // namespace rt
