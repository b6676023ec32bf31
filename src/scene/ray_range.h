// The range a ray's numbers must lie in for every backend: Embree's own rule, which the naive
// backend shares so that both see the same rays.
//
// Embree 3.13.5 (kernels/common/ray.h, RayK<K>::valid and Ray::valid) accepts a ray when
//   |org.x|, |org.y|, |org.z|, |dir.x|, |dir.y|, |dir.z| <= FLT_LARGE = 1.844e18f
//   (common/math/constants.h; NaN fails every comparison), and |tnear| <= ∞ and |tfar| <= ∞
//   (only NaN fails);
// its traversal (kernels/bvh/bvh_intersector1.cpp, bvh_intersector_hybrid.cpp) asserts that
// rule and tnear >= 0. Debian's build keeps the assertions: one ray outside the rule aborts the
// process (SIGABRT, exit 134). Ours is that rule plus a non-zero direction; tnear is always 0.
#pragma once

namespace rt {

// The largest |coordinate| of a ray's origin or direction: Embree's FLT_LARGE.
inline constexpr float kMaxRayComponent = 1.844e18f;

// |x| <= kMaxRayComponent; false for NaN and ±∞.
inline bool withinRayRange(float x) { return x <= kMaxRayComponent && x >= -kMaxRayComponent; }

}  // namespace rt
