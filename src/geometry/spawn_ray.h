// Rays leaving a surface: their origin moved off it by the scene's offset rule (float_error.h),
// toward the side the new ray travels. The one place spawned rays are built, and each is checked
// there (isTraceable, ray.h): one that would leave the ray range, from a hit too far out (an
// infinite plane's, far from the camera), is dropped, never handed to a backend.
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

// The segment from `origin` to origin + toTarget, reaching it at t = 1; t = 2 when toTarget is out
// of range.
inline Ray rayToTarget(const glm::vec3& origin, const glm::vec3& toTarget) {
  const Ray ray{origin, toTarget, 1.0f};
  if (isTraceable(ray)) return ray;
  // Two points in range may lie up to twice the range apart: then the halved direction (exact)
  // reaches the target at t = 2 instead.
  return traceableOrDropped(Ray{origin, 0.5f * toTarget, 2.0f});
}

// A ray from the surface along `direction`, unbounded.
inline Ray spawnRay(const SurfaceInteraction& si, const glm::vec3& direction,
                    const WhittedSettings& settings) {
  return traceableOrDropped(Ray{spawnOrigin(si, direction, settings), direction});
}

// A ray from the surface to `target`, which it reaches at t = 1 (a shadow ray toward a point
// light; t = 2 when the offset to it is out of range); `toward` is the unit direction to the
// target, which picks the side to leave from.
inline Ray spawnRayTo(const SurfaceInteraction& si, const glm::vec3& toward,
                      const glm::vec3& target, const WhittedSettings& settings) {
  const glm::vec3 origin = spawnOrigin(si, toward, settings);
  return rayToTarget(origin, target - origin);
}

}  // namespace rt
