// Rays leaving a surface: their origin moved off it by the scene's offset rule (float_error.h),
// toward the side the new ray travels. The one place spawned rays are built.
#pragma once

#include "float_error.h"
#include "ray.h"
#include "scene.h"
#include "surface_interaction.h"

namespace rt {

// The surface point si.p moved off the surface, along its geometric normal, to w's side.
inline glm::vec3 spawnOrigin(const SurfaceInteraction& si, const glm::vec3& w,
                             const WhittedSettings& settings) {
  switch (settings.rayOffset) {
    case RayOffset::ErrorBound: return offsetRayOrigin(si.p, si.pError, si.ng, w);
    case RayOffset::Epsilon: return offsetRayOriginEpsilon(si.p, si.ng, w, settings.rayEpsilon);
    case RayOffset::Ulp256: return offsetRayOriginUlp256(si.p, si.ng, w);
  }
  return offsetRayOrigin(si.p, si.pError, si.ng, w);  // not reached: the switch names every rule
}

// A ray from the surface along `direction`, unbounded.
inline Ray spawnRay(const SurfaceInteraction& si, const glm::vec3& direction,
                    const WhittedSettings& settings) {
  return Ray{spawnOrigin(si, direction, settings), direction};
}

// A ray from the surface to `target`, which it reaches at t = 1 (a shadow ray toward a point
// light); `toward` is the unit direction to the target, which picks the side to leave from.
inline Ray spawnRayTo(const SurfaceInteraction& si, const glm::vec3& toward,
                      const glm::vec3& target, const WhittedSettings& settings) {
  const glm::vec3 origin = spawnOrigin(si, toward, settings);
  return Ray{origin, target - origin, 1.0f};
}

}  // namespace rt
