#include "spawn_ray.h"

namespace rt {

glm::vec3 spawnOrigin(const SurfaceInteraction& si, const glm::vec3& w,
                      const WhittedSettings& settings) {
  switch (settings.rayOffset) {
    case RayOffset::ErrorBound: return offsetRayOrigin(si.p, si.pError, si.ng, w);
    case RayOffset::Epsilon: return offsetRayOriginEpsilon(si.p, si.ng, w, settings.rayEpsilon);
    case RayOffset::Ulp256: return offsetRayOriginUlp256(si.p, si.ng, w);
  }
  return offsetRayOrigin(si.p, si.pError, si.ng, w);  // not reached: the switch names every rule
}

}  // namespace rt
