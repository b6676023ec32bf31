// intersectPlaneRows (geometry/plane_lanes.h) against the scalar intersectPlane it mirrors: for
// every ray of a 16-wide packet, the same hit or miss and the same bits in t, over planes along
// the axes and tilted, rays parallel to the plane (n·d = 0, with signed zeros), pointing away,
// starting on the plane, cut by tMax (0, just past or short of the hit, infinite), far out, and
// with direction components so unequal that the order of n·d's sum shows in its bits.
#include <bit>
#include <random>

#include <gtest/gtest.h>

#include "plane_intersect.h"
#include "plane_lanes.h"

using glm::vec3;

namespace {

bool sameBits(double a, double b) {
  return std::bit_cast<uint64_t>(a) == std::bit_cast<uint64_t>(b);
}

vec3 randomDirection(std::mt19937& rng, const vec3& normal) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const unsigned kind = rng() % 6;
  if (kind == 0) {  // parallel to an axis plane: a zero of either sign along its normal
    vec3 d(u(rng), u(rng), u(rng));
    for (int c = 0; c < 3; ++c)
      if (normal[c] != 0.0f) d[c] = rng() % 2 ? 0.0f : -0.0f;
    return d;
  }
  if (kind == 1) return vec3(0.0f, rng() % 2 ? 1.0f : -1.0f, 0.0f);
  // components of very different sizes, whose products n·d no longer sum exactly in double
  if (kind == 2) return vec3(u(rng), 1e-9f * u(rng), 1e-18f * u(rng));
  return vec3(u(rng), u(rng), u(rng));
}

}  // namespace

TEST(PlaneLanes, EveryRayHasTheScalarHitsBits) {
  std::mt19937 rng(20261225);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<rt::Plane> planes(3);
  planes[0].point = vec3(0, -1, 0), planes[0].normal = vec3(0, 1, 0);
  planes[1].point = vec3(3, 2, -7), planes[1].normal = glm::normalize(vec3(0.3f, -0.2f, 0.9f));
  planes[2].point = vec3(1e6f, 0, 0), planes[2].normal = vec3(-1, 0, 0);
  size_t hits = 0, misses = 0, cut = 0;
  for (int round = 0; round < 20000; ++round) {
    const rt::Plane& plane = planes[rng() % planes.size()];
    alignas(64) float org[3][16], dir[3][16], tMax[16];
    alignas(64) double t[16];
    static const float kScales[] = {1.0f, 100.0f, 1e5f, 3e7f};
    for (int k = 0; k < 16; ++k) {
      const float scale = kScales[rng() % 4];
      vec3 o = scale * vec3(u(rng), u(rng), u(rng));
      if (rng() % 10 == 0) o = plane.point;  // on the plane
      const vec3 d = randomDirection(rng, plane.normal);
      const unsigned cutKind = rng() % 5;
      const double exact = rt::intersectPlane(plane, o, d, std::numeric_limits<double>::infinity());
      float limit = std::numeric_limits<float>::infinity();
      if (cutKind == 0) limit = 0.0f;
      if (cutKind == 1 && exact > 0.0) limit = std::nextafter(float(exact), 0.0f);
      if (cutKind == 2 && exact > 0.0) limit = std::nextafter(float(exact), 1e30f);
      if (cutKind == 3) limit = scale * 0.5f;
      for (int c = 0; c < 3; ++c) org[c][k] = o[c], dir[c][k] = d[c];
      tMax[k] = limit;
    }
    const rt::RayRows rows{{org[0], org[1], org[2]}, {dir[0], dir[1], dir[2]}, 16};
    const uint32_t found = rt::intersectPlaneRows(plane, rows, tMax, t);
    for (int k = 0; k < 16; ++k) {
      const vec3 o(org[0][k], org[1][k], org[2][k]), d(dir[0][k], dir[1][k], dir[2][k]);
      const double expected = rt::intersectPlane(plane, o, d, double(tMax[k]));
      ASSERT_TRUE(sameBits(t[k], expected))
          << "round " << round << " ray " << k << ": " << t[k] << " against " << expected;
      ASSERT_EQ((found >> k) & 1u, expected > 0.0 ? 1u : 0u) << "round " << round << " ray " << k;
      if (expected > 0.0)
        ++hits;
      else
        ++misses;
      cut += expected < 0.0 &&
             rt::intersectPlane(plane, o, d, std::numeric_limits<double>::infinity()) > 0.0;
    }
  }
  // Hits, misses, and misses that only the ray's range made.
  EXPECT_GT(hits, 40000u);
  EXPECT_GT(misses, 50000u);
  EXPECT_GT(cut, 20000u);
}
