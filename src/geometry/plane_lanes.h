// intersectPlane (plane_intersect.h) for a packet of rays at once, in the target's double lanes:
// lane by lane the same double operations in the same order (every target builds with
// -ffp-contract=off), so each lane's t has the bits the scalar routine gives it. The rays come as
// the rows of a structure-of-arrays packet (Embree's RTCRay16 layout: one row per component).
#pragma once

#include <cstddef>
#include <cstdint>
#include <experimental/simd>

#include "float_lanes.h"
#include "scene.h"

namespace rt {

namespace plane_lanes {
namespace stdx = std::experimental;
using DoubleLanes = stdx::native_simd<double>;
}  // namespace plane_lanes

// A packet's rays: pointers to the rows of their origin and direction components (each
// `count` floats long, count a multiple of the double lanes' width).
struct RayRows {
  const float* origin[3];
  const float* direction[3];
  size_t count;
};

// For each ray k of `rays`: t[k] = intersectPlane(plane, o_k, d_k, double(tMax[k])), the hit
// within (0, tMax[k]) or -1; returns the rays with a hit as bits (ray k: bit k; count ≤ 32).
inline uint32_t intersectPlaneRows(const Plane& plane, const RayRows& rays, const float* tMax,
                                   double* t) {
  using plane_lanes::DoubleLanes;
  constexpr size_t kWidth = DoubleLanes::size();
  const auto row = [](const float* values, size_t first) {
    return DoubleLanes([&](auto k) { return double(values[first + k]); });
  };
  const double nx = plane.normal.x, ny = plane.normal.y, nz = plane.normal.z;
  const double qx = plane.point.x, qy = plane.point.y, qz = plane.point.z;
  uint32_t found = 0;
  for (size_t first = 0; first < rays.count; first += kWidth) {
    const DoubleLanes dx = row(rays.direction[0], first), dy = row(rays.direction[1], first),
                      dz = row(rays.direction[2], first);
    const DoubleLanes nd = nx * dx + ny * dy + nz * dz;
    const DoubleLanes ox = row(rays.origin[0], first), oy = row(rays.origin[1], first),
                      oz = row(rays.origin[2], first);
    const DoubleLanes lanes = (nx * (qx - ox) + ny * (qy - oy) + nz * (qz - oz)) / nd;
    const auto hit = !(nd == 0.0) && lanes > 0.0 && lanes < row(tMax, first);
    DoubleLanes out = -1.0;
    where(hit, out) = lanes;
    out.copy_to(t + first, std::experimental::element_aligned);
    found |= laneBits(hit) << first;
  }
  return found;
}

}  // namespace rt
