// Rays that start exactly on a triangle's plane: a point of an axis-aligned triangle is exact, so
// its spawned rays get a zero offset (float_error.h) and start on the plane. Embree's robust
// triangle test keeps t >= tnear, its fast one t > tnear: with tnear = 0 the robust traversal hit
// the plane the ray leaves at t = 0, and glTF samples made of such planes rendered blank.
#include <array>
#include <cstdio>

#include <gtest/gtest.h>

#include "embree_intersector.h"
#include "scene_builder.h"

using glm::vec3;

namespace {

// One triangle in the plane z = 0, facing +z, and nothing else.
rt::Scene planeTriangle() {
  rt::test::SceneBuilder b(8, 8);
  rt::TriangleMesh m;
  m.name = "tri";
  m.positions = {vec3(-1, -1, 0), vec3(1, -1, 0), vec3(0, 1, 0)};
  m.triangles = {{0, 1, 2}};
  b.mesh(m);
  return b.build();
}

// Rays from exact points of the plane inside the triangle, leaving it to either side.
std::array<rt::Ray, 16> raysLeavingThePlane() {
  std::array<rt::Ray, 16> rays;
  for (size_t i = 0; i < rays.size(); ++i) {
    const float x = -0.4f + 0.05f * float(i), y = -0.5f + 0.03f * float(i);
    const float z = i % 2 ? 1.0f : -1.0f;
    rays[i] = rt::Ray{vec3(x, y, 0.0f), vec3(0.3f - 0.04f * float(i), 0.2f, z), 1.0f};
  }
  return rays;
}

class EmbreeRayStart : public ::testing::TestWithParam<bool> {};  // robust or fast

TEST_P(EmbreeRayStart, ARayLeavingATrianglesPlaneFromItDoesNotHitIt) {
  const rt::Scene scene = planeTriangle();
  const rt::EmbreeIntersector embree(scene, rt::EmbreeOptions{.robust = GetParam()});
  const std::array<rt::Ray, 16> rays = raysLeavingThePlane();
  std::array<rt::Hit, 16> hits;
  std::array<rt::Color, 16> light;
  embree.intersectCoherent(rays, hits);
  embree.transmittanceCoherent(rays, light);
  for (size_t i = 0; i < rays.size(); ++i) {
    SCOPED_TRACE(i);
    rt::Hit hit;
    EXPECT_FALSE(embree.intersect(rays[i], hit)) << "t = " << hit.t;
    EXPECT_FALSE(hits[i].found()) << "packet: t = " << hits[i].t;
    EXPECT_EQ(embree.transmittance(rays[i]), rt::Color(1.0f));
    EXPECT_EQ(light[i], rt::Color(1.0f)) << "packet";
  }
}

// The smallest tnear that rejects t = 0 keeps every true hit: the same points seen from z = ±1.
TEST_P(EmbreeRayStart, RaysFromOffThePlaneStillHitIt) {
  const rt::Scene scene = planeTriangle();
  const rt::EmbreeIntersector embree(scene, rt::EmbreeOptions{.robust = GetParam()});
  for (const rt::Ray& leaving : raysLeavingThePlane()) {
    const rt::Ray back{leaving.origin + leaving.direction, -leaving.direction, 2.0f};
    rt::Hit hit;
    ASSERT_TRUE(embree.intersect(back, hit));
    EXPECT_FLOAT_EQ(hit.t, 1.0f);
    EXPECT_EQ(embree.transmittance(back), rt::Color(0.0f));
  }
}

INSTANTIATE_TEST_SUITE_P(Traversals, EmbreeRayStart, ::testing::Values(true, false),
                         [](const auto& info) { return info.param ? "Robust" : "Fast"; });

}  // namespace
