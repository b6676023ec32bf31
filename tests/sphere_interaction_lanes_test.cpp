// sphereInteractions (geometry/surface_interaction.h) and sphereDifferentials
// (geometry/ray_differential.h) against the scalar surfaceInteraction and surfaceDifferentials
// they mirror: for every hit, the same bits in every member, over spheres near and far from the
// origin, large and tiny, points off the surface on either side (as a float t leaves them), at
// the centre itself (the zero-length fallback normal), signed zeros in the rays, a textured
// material (TEXCOORD_0 from the sphere's parameterisation), a checkered one, footprints with and
// without the normal's change, grazing rays, and a scene origin moved off zero, in batches of
// every length from 1 to 13 (whole lane blocks and a remainder).
#include <bit>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "lane_test_vectors.h"
#include "ray_differential.h"
#include "surface_interaction.h"

using glm::vec3;

namespace {

rt::Scene sphereScene() {
  rt::Scene scene;
  scene.materials.resize(3);
  scene.materials[1].diffuseTexture.image = 0;  // textured: the hit carries its TEXCOORD_0
  scene.materials[2].checker = rt::Checker{};   // checkered: the footprint's pattern steps
  scene.origin = glm::dvec3(1024.5, -3.25, 1e6);
  const struct {
    vec3 center;
    float radius;
  } spheres[] = {{vec3(0, 0, -5), 1.0f},      {vec3(3e4f, -2e4f, 7e3f), 250.0f},
                 {vec3(0.5f, 0, 0), 1e-3f},   {vec3(-0.0f, 0.0f, -0.0f), 2.0f},
                 {vec3(1e6f, 1e6f, 0), 3e5f}, {vec3(-7, 2.5f, 1), 0.75f}};
  for (size_t i = 0; i < std::size(spheres); ++i) {
    rt::Sphere s;
    s.center = spheres[i].center;
    s.radius = spheres[i].radius;
    s.material = uint32_t(i % 3);
    s.objectId = uint32_t(10 + i);
    scene.spheres.push_back(s);
  }
  return scene;
}

}  // namespace

TEST(SphereInteractionLanes, EveryHitHasTheScalarInteractionsBits) {
  const rt::Scene scene = sphereScene();
  std::mt19937 rng(20261225);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  size_t checked = 0, atCentre = 0;
  for (int round = 0; round < 4000; ++round) {
    const size_t count = 1 + size_t(round % 13);
    std::vector<rt::Ray> rays(count);
    std::vector<rt::Hit> hits(count);
    for (size_t k = 0; k < count; ++k) {
      const uint32_t shape = uint32_t(rng() % scene.spheres.size());
      const rt::Sphere& s = scene.spheres[shape];
      // a ray from a point around the sphere through a point near its surface
      const vec3 target = s.center + s.radius * (1.0f + 1e-5f * u(rng)) *
                                         glm::normalize(vec3(u(rng), u(rng), u(rng)) + 1e-3f);
      rt::Ray& ray = rays[k];
      ray.origin = s.center + 4.0f * s.radius * vec3(u(rng), u(rng), u(rng));
      if (rng() % 8 == 0) ray.origin.x = rng() % 2 ? 0.0f : -0.0f;
      // t anywhere in [1/4, 4), so that o + t·d rounds in double
      hits[k].t = std::ldexp(1.0f + 0.5f * (u(rng) + 1.0f), int(rng() % 4) - 2);
      ray.direction = (target - ray.origin) / hits[k].t;
      if (rng() % 8 == 0) ray.direction.y = -0.0f;
      if (rng() % 40 == 0) {  // the hit point at the centre: the fallback normal
        ray.origin = s.center;
        hits[k].t = 0.0f;
        ++atCentre;
      }
      hits[k].kind = rt::ShapeKind::Sphere;
      hits[k].shape = shape;
      ASSERT_TRUE(rt::laneSphereHit(scene, hits[k]));
    }
    ASSERT_EQ(rt::test::firstLaneMismatch(scene, rays, hits, rt::sphereInteractions), count)
        << "round " << round;
    checked += count;
  }
  EXPECT_GT(checked, 20000u);
  EXPECT_GT(atCentre, 300u);
}

TEST(SphereInteractionLanes, ATransformedSphereIsNotTaken) {
  rt::Scene scene = sphereScene();
  scene.transforms.emplace_back();
  scene.spheres[0].transform = 0;
  rt::Hit hit;
  hit.kind = rt::ShapeKind::Sphere;
  EXPECT_FALSE(rt::laneSphereHit(scene, hit));
  hit.shape = 1;
  EXPECT_TRUE(rt::laneSphereHit(scene, hit));
  hit.kind = rt::ShapeKind::Plane;
  EXPECT_FALSE(rt::laneSphereHit(scene, hit));
}

TEST(SphereInteractionLanes, EveryFootprintHasTheScalarDifferentialsBits) {
  const rt::Scene scene = sphereScene();
  std::mt19937 rng(20261226);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const auto same = [](const auto& a, const auto& b) {
    return std::memcmp(&a, &b, sizeof(a)) == 0;
  };
  size_t checked = 0, grazing = 0, patterned = 0;
  for (int round = 0; round < 4000; ++round) {
    const size_t count = 1 + size_t(round % 13);
    std::vector<rt::Ray> rays(count);
    std::vector<rt::Hit> hits(count);
    std::vector<rt::SurfaceInteraction> sis(count);
    std::vector<glm::vec3> directions(count);
    std::vector<rt::RayDifferential> differentials(count);
    std::vector<rt::SurfaceDifferentials> lanes(count);
    std::vector<uint8_t> curvature(count);
    std::vector<rt::SphereFootprintRef> refs;
    for (size_t k = 0; k < count; ++k) {
      uint32_t shape = uint32_t(rng() % scene.spheres.size());
      while (scene.materials[scene.spheres[shape].material].textured())
        shape = uint32_t(rng() % scene.spheres.size());
      const rt::Sphere& s = scene.spheres[shape];
      const vec3 target =
          s.center + s.radius * glm::normalize(vec3(u(rng), u(rng), u(rng)) + 1e-3f);
      rays[k].origin = s.center + 4.0f * s.radius * vec3(u(rng), u(rng), u(rng));
      rays[k].direction = target - rays[k].origin;
      hits[k].t = 1.0f;
      hits[k].kind = rt::ShapeKind::Sphere;
      hits[k].shape = shape;
      sis[k] = rt::surfaceInteraction(scene, rays[k], hits[k]);
      directions[k] = glm::normalize(rays[k].direction);
      if (rng() % 10 == 0) {  // grazing: d ⟂ ng, the footprint bounded at 10^4 times
        const vec3 n = sis[k].ng;
        directions[k] = glm::normalize(glm::cross(n, vec3(u(rng), u(rng), u(rng))));
        ++grazing;
      }
      const float step = s.radius * 1e-3f * (1.0f + u(rng));
      differentials[k] = {step * vec3(u(rng), u(rng), 0.0f), step * vec3(0.0f, u(rng), u(rng)),
                          1e-3f * vec3(u(rng), u(rng), u(rng)),
                          1e-3f * vec3(u(rng), u(rng), u(rng))};
      curvature[k] = rng() % 3 != 0;
      patterned += scene.materials[s.material].checker.has_value();
      ASSERT_TRUE(rt::laneSphereFootprint(scene, hits[k], sis[k]));
      lanes[k].dndx = lanes[k].dpatterndy = vec3(7.0f);  // overwritten
      refs.push_back({&hits[k], &sis[k], &rays[k].origin, &directions[k], &differentials[k],
                      curvature[k] != 0, &lanes[k]});
    }
    rt::sphereDifferentials(scene, refs);
    for (size_t k = 0; k < count; ++k) {
      rt::SurfaceDifferentials scalar;
      rt::surfaceDifferentials(scene, hits[k], sis[k], rays[k].origin, directions[k],
                               differentials[k], curvature[k] != 0, scalar);
      const rt::SurfaceDifferentials& got = lanes[k];
      ASSERT_TRUE(same(got.dpdx, scalar.dpdx) && same(got.dpdy, scalar.dpdy) &&
                  same(got.dndx, scalar.dndx) && same(got.dndy, scalar.dndy) &&
                  same(got.duvdx, scalar.duvdx) && same(got.duvdy, scalar.duvdy) &&
                  same(got.dpatterndx, scalar.dpatterndx) &&
                  same(got.dpatterndy, scalar.dpatterndy))
          << "round " << round << " hit " << k;
      ++checked;
    }
  }
  EXPECT_GT(checked, 20000u);
  EXPECT_GT(grazing, 1000u);
  EXPECT_GT(patterned, 5000u);
}
