// Sphere and plane intersection against hand-computed hits, and spawned rays that must not re-hit.
#include <random>

#include <gtest/gtest.h>

#include "float_error.h"
#include "plane_intersect.h"
#include "scene_builder.h"
#include "sphere_intersect.h"
#include "surface_interaction.h"

using glm::dvec3;
using glm::vec3;
constexpr float kInf = std::numeric_limits<float>::infinity();

TEST(Sphere, HitFromOutside) {
  const auto r =
      rt::intersectSphere<float>(vec3(0, 0, 5), vec3(0, 0, -1), vec3(0), 1.0f, 0.0f, kInf);
  ASSERT_EQ(r.count, 2);
  EXPECT_FLOAT_EQ(r.t[0], 4.0f);
  EXPECT_FLOAT_EQ(r.t[1], 6.0f);
}

TEST(Sphere, UnnormalisedDirectionScalesT) {
  const auto r =
      rt::intersectSphere<float>(vec3(0, 0, 5), vec3(0, 0, -2), vec3(0), 1.0f, 0.0f, kInf);
  ASSERT_EQ(r.count, 2);
  EXPECT_FLOAT_EQ(r.t[0], 2.0f);
  EXPECT_FLOAT_EQ(r.t[1], 3.0f);
}

TEST(Sphere, FromInsideOnlyTheExit) {
  const auto r =
      rt::intersectSphere<float>(vec3(0.5f, 0, 0), vec3(-1, 0, 0), vec3(0), 2.0f, 0.0f, kInf);
  ASSERT_EQ(r.count, 1);
  EXPECT_FLOAT_EQ(r.t[0], 2.5f);
}

TEST(Sphere, TangentTouchesOnce) {
  const auto r =
      rt::intersectSphere<float>(vec3(0, 1, 5), vec3(0, 0, -1), vec3(0), 1.0f, 0.0f, kInf);
  ASSERT_GE(r.count, 1);
  EXPECT_FLOAT_EQ(r.t[0], 5.0f);
  const auto miss =
      rt::intersectSphere<float>(vec3(0, 1.001f, 5), vec3(0, 0, -1), vec3(0), 1.0f, 0.0f, kInf);
  EXPECT_EQ(miss.count, 0);
}

TEST(Sphere, BehindTheOriginIsAMiss) {
  const auto r =
      rt::intersectSphere<float>(vec3(0, 0, 5), vec3(0, 0, 1), vec3(0), 1.0f, 0.0f, kInf);
  EXPECT_EQ(r.count, 0);
}

TEST(Sphere, SegmentEndCutsRoots) {
  const auto r =
      rt::intersectSphere<float>(vec3(0, 0, 5), vec3(0, 0, -1), vec3(0), 1.0f, 0.0f, 5.0f);
  ASSERT_EQ(r.count, 1);
  EXPECT_FLOAT_EQ(r.t[0], 4.0f);
}

TEST(Sphere, DoubleMatchesClosedForm) {
  // o = (3, 4, 0) towards −x through a sphere of radius 5 at the origin: roots at x = ±3.
  const auto r = rt::intersectSphere<double>(dvec3(3, 4, 0) + dvec3(10, 0, 0), dvec3(-1, 0, 0),
                                             dvec3(0), 5.0, 0.0, 1e300);
  ASSERT_EQ(r.count, 2);
  EXPECT_DOUBLE_EQ(r.t[0], 10.0);
  EXPECT_DOUBLE_EQ(r.t[1], 16.0);
}

TEST(Plane, HitParallelAndBehind) {
  const rt::Plane floor{vec3(0, -1, 0), vec3(0, 1, 0), 0, 0};
  EXPECT_DOUBLE_EQ(rt::intersectPlane(floor, vec3(0, 1, 0), vec3(0, -1, 0), 1e30), 2.0);
  EXPECT_DOUBLE_EQ(rt::intersectPlane(floor, vec3(0, 1, 0), vec3(0, -2, 0), 1e30), 1.0);
  EXPECT_LT(rt::intersectPlane(floor, vec3(0, 1, 0), vec3(1, 0, 0), 1e30), 0.0);  // parallel
  EXPECT_LT(rt::intersectPlane(floor, vec3(0, 1, 0), vec3(0, 1, 0), 1e30), 0.0);  // pointing away
  // beyond the segment
  EXPECT_LT(rt::intersectPlane(floor, vec3(0, 1, 0), vec3(0, -1, 0), 1.5), 0.0);
  const rt::Plane tilted{vec3(0, 0, 0), glm::normalize(vec3(1, 1, 0)), 0, 0};
  EXPECT_NEAR(rt::intersectPlane(tilted, vec3(2, 0, 0), vec3(-1, 0, 0), 1e30), 2.0, 1e-12);
}

// A ray leaving a sphere at a random point, offset by the hit's error bound, must not see that
// sphere again when it leaves outwards, and must see only the far side when it goes inwards.
class SpawnedRays : public ::testing::TestWithParam<float> {};

TEST_P(SpawnedRays, NeverReHitTheirSphere) {
  const float shift = GetParam();
  rt::test::SceneBuilder b;
  b.sphere(vec3(shift, shift * 0.5f, -shift), 1.0f);
  const rt::Scene scene = b.build();
  const rt::Sphere& s = scene.spheres[0];
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  int reHits = 0, missedExits = 0;
  for (int i = 0; i < 20000; ++i) {
    vec3 target(uniform(rng), uniform(rng), uniform(rng));
    if (glm::length(target) < 1e-3f) continue;
    target = glm::normalize(target);
    const vec3 origin = s.center + 4.0f * target;
    rt::Ray ray{origin, -target};
    auto roots =
        rt::intersectSphere<float>(ray.origin, ray.direction, s.center, s.radius, 0.0f, kInf);
    if (roots.count == 0) continue;
    rt::Hit hit{.t = roots.t[0], .kind = rt::ShapeKind::Sphere};
    const rt::SurfaceInteraction si = rt::surfaceInteraction(scene, ray, hit);
    vec3 w(uniform(rng), uniform(rng), uniform(rng));
    if (glm::length(w) < 1e-3f) continue;
    w = glm::normalize(w);
    const vec3 o = rt::offsetRayOrigin(si.p, si.pError, si.ng, w);
    const auto again = rt::intersectSphere<float>(o, w, s.center, s.radius, 0.0f, kInf);
    // Inward rays within 0.01 of grazing cut a chord shorter than 0.02·r, inside the error of
    // the float discriminant: only rays clear of that band are held to finding the exit.
    const float cosine = glm::dot(w, si.ng);
    if (cosine > 0.0f)
      reHits += again.count;
    else if (cosine < -0.01f && again.count != 1)
      ++missedExits;
  }
  EXPECT_EQ(reHits, 0);
  EXPECT_EQ(missedExits, 0);
}

INSTANTIATE_TEST_SUITE_P(Offsets, SpawnedRays, ::testing::Values(0.0f, 1e2f, 1e4f, 1e5f));
