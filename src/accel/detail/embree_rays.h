// Our rays in Embree's single-ray and 16-wide layouts. Private to the Embree backend: only
// embree_intersector.cpp includes it (every Embree call stays in that one translation unit).
#pragma once

#include <cstddef>
#include <limits>

#include <embree3/rtcore.h>

#include "ray.h"

namespace rt {

// tnear for Embree: its robust triangle test keeps t >= tnear (the fast one t > tnear), so a ray
// spawned exactly on an axis-aligned triangle (zero offset: the point is exact) would hit it at
// t = 0. The smallest normal float rejects that and survives denormals-are-zero.
inline float embreeTNear(bool robust) { return robust ? std::numeric_limits<float>::min() : 0.0f; }

inline void initRay(RTCRay& r, const Ray& ray, float tNear) {
  r.org_x = ray.origin.x;
  r.org_y = ray.origin.y;
  r.org_z = ray.origin.z;
  r.tnear = tNear;
  r.dir_x = ray.direction.x;
  r.dir_y = ray.direction.y;
  r.dir_z = ray.direction.z;
  r.time = 0.0f;
  r.tfar = ray.tMax;
  r.mask = ~0u;
  r.id = 0;
  r.flags = 0;
}

inline constexpr size_t kPacket = 16;

// Lane i of a 16-wide packet from `ray`, with the lane as its id.
inline void setLane(RTCRay16& r, size_t i, const Ray& ray, float tNear) {
  r.org_x[i] = ray.origin.x;
  r.org_y[i] = ray.origin.y;
  r.org_z[i] = ray.origin.z;
  r.tnear[i] = tNear;
  r.dir_x[i] = ray.direction.x;
  r.dir_y[i] = ray.direction.y;
  r.dir_z[i] = ray.direction.z;
  r.time[i] = 0.0f;
  r.tfar[i] = ray.tMax;
  r.mask[i] = ~0u;
  r.id[i] = unsigned(i);
  r.flags[i] = 0;
}

// An unused lane: valid = 0 keeps Embree off it; its fields are still finite.
inline void clearLane(RTCRay16& r, size_t i) {
  setLane(r, i, Ray{glm::vec3(0.0f), glm::vec3(0, 0, 1), 0.0f}, 0.0f);
}

}  // namespace rt
