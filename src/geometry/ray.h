// Rays and the hits an intersector reports.
#pragma once

#include <cstdint>
#include <limits>

#include <glm/vec3.hpp>

#include "scene.h"

namespace rt {

struct Ray {
  glm::vec3 origin{0.0f};
  glm::vec3 direction{0, 0, -1};  // need not be unit length; t is measured in its units
  float tMax = std::numeric_limits<float>::infinity();
};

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
