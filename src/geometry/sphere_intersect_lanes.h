// The stable ray/sphere routine of sphere_intersect.h for eight rays at once against one sphere:
// lane by lane the same float operations in the same order (with -ffp-contract=off), so every
// root has the bits the scalar routine gives it. The scalar routine's rescue for an origin inside
// the sphere (sphere_detail::exitFromInside, in double) is left to the caller: the lanes that may
// need it are flagged.
#pragma once

#include <glm/vec3.hpp>

#include "float_error.h"
#include "float_lanes.h"

namespace rt {

// Eight rays, origin and direction per component.
struct RayLanes {
  FloatLanes ox, oy, oz, dx, dy, dz;
};

struct SphereLaneRoots {
  FloatLanes first, second;  // the accepted roots in increasing order
  LaneMask one, two;         // lanes with at least one root, with two
  // Lanes with no root whose origin is not clearly outside (|f|² ≤ r²(1 + 1e-4), f the origin
  // less the centre; or NaN): the scalar routine's inside rescue decides them. Beyond that margin,
  // far above float's rounding of |f|², its double test c < 0 cannot pass.
  LaneMask rescue;
};

// intersectSphere<float> with QuadraticForm::Stable, minus the rescue, on each lane.
inline SphereLaneRoots intersectSphereLanes(const RayLanes& r, const glm::vec3& center,
                                            float radius, const FloatLanes& tMin,
                                            const FloatLanes& tMax) {
  const FloatLanes fx = r.ox - center.x, fy = r.oy - center.y, fz = r.oz - center.z;
  const FloatLanes a = r.dx * r.dx + r.dy * r.dy + r.dz * r.dz;
  const FloatLanes bHalf = -(fx * r.dx + fy * r.dy + fz * r.dz);
  const FloatLanes s = bHalf / a;
  const FloatLanes lx = fx + s * r.dx, ly = fy + s * r.dy, lz = fz + s * r.dz;
  const float r2 = radius * radius;
  const FloatLanes disc = a * (r2 - (lx * lx + ly * ly + lz * lz));
  const FloatLanes ff = fx * fx + fy * fy + fz * fz;
  const FloatLanes c = ff - r2;
  const FloatLanes root = sqrt(disc);
  const FloatLanes q = bHalf + copysign(root, bHalf);
  // The scalar routine returns early where !(a > 0), disc < 0 or q == 0 (NaN goes on).
  const LaneMask ok = a > 0.0f && !(disc < 0.0f) && !(q == 0.0f);
  FloatLanes t0 = c / q, t1 = q / a;
  const LaneMask swap = t0 > t1;
  const FloatLanes lo = t0;
  where(swap, t0) = t1;
  where(swap, t1) = lo;
  const FloatLanes base = gamma<float>(6) * (ff + r2) / abs(q);
  const LaneMask accept0 = ok && t0 > tMin && t0 > base + gamma<float>(8) * abs(t0) && t0 < tMax;
  const LaneMask accept1 = ok && t1 > tMin && t1 > base + gamma<float>(8) * abs(t1) && t1 < tMax;
  SphereLaneRoots out;
  out.first = t1;
  where(accept0, out.first) = t0;
  out.second = t1;
  out.one = accept0 || accept1;
  out.two = accept0 && accept1;
  out.rescue = !out.one && !(ff > r2 * 1.0001f);
  return out;
}

// The inside rescue's first test on each lane (sphere_detail::exitFromInside: is the origin
// strictly inside, c < −γ₆(f·f + r²) in double), as bit k: a lane flagged for the rescue whose
// origin fails it has no root, and needs no scalar call.
inline unsigned insideLanes(const RayLanes& r, const glm::vec3& center, float radius) {
  using Doubles = std::experimental::fixed_size_simd<double, kFloatLanes>;
  const auto wide = [](const FloatLanes& x) {
    return std::experimental::static_simd_cast<Doubles>(x);
  };
  const Doubles fx = wide(r.ox) - double(center.x), fy = wide(r.oy) - double(center.y),
                fz = wide(r.oz) - double(center.z);
  const Doubles ff = fx * fx + fy * fy + fz * fz;
  const double r2 = double(radius) * double(radius);
  const Doubles c = ff - r2;
  return laneBits(c < -gamma<double>(6) * (ff + r2));
}

// Lane k's accepted roots into t[0, count), in increasing order; their count (0 to 2). A rescue
// lane reads as none: its caller runs the scalar routine.
inline int laneRoots(const SphereLaneRoots& roots, int k, float t[2]) {
  if (!roots.one[k]) return 0;
  t[0] = roots.first[k];
  t[1] = roots.second[k];
  return roots.two[k] ? 2 : 1;
}

}  // namespace rt
