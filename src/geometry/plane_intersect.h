// Ray/infinite-plane intersection, in double: one per plane per ray, so the exact sign of a
// spawned ray's distance to its own plane costs nothing worth saving.
#pragma once

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "scene.h"

namespace rt {

// t in (0, tMax) where o + t·d meets the plane, or a negative value on a miss.
inline double intersectPlane(const Plane& plane, const glm::vec3& o, const glm::vec3& d,
                             double tMax) {
  const glm::dvec3 n(plane.normal);
  const double nd = glm::dot(n, glm::dvec3(d));
  if (nd == 0.0) return -1.0;
  const double t = glm::dot(n, glm::dvec3(plane.point) - glm::dvec3(o)) / nd;
  return (t > 0.0 && t < tMax) ? t : -1.0;
}

}  // namespace rt
