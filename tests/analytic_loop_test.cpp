// Few analytic shapes tested in a loop beside Embree's BVH (EmbreeOptions::analyticLoopUpTo)
// against the same shapes as Embree user geometry: the same routine on the same interval, so
// every repository scene must render the same bits, with the same ray counts, either way; and
// the loop's box prefilter must keep every hit of rays that graze a shape's box.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "embree_intersector.h"
#include "renderer.h"
#include "scene_builder.h"
#include "scene_loader.h"

namespace fs = std::filesystem;
using glm::vec3;

namespace {

rt::EmbreeOptions loopUpTo(size_t n) {
  rt::EmbreeOptions o;
  o.analyticLoopUpTo = n;
  return o;
}

bool sameBits(const rt::Framebuffer& a, const rt::Framebuffer& b) {
  if (a.width != b.width || a.height != b.height) return false;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      for (int c = 0; c < 3; ++c)
        if (std::memcmp(&a.at(x, y)[c], &b.at(x, y)[c], sizeof(float)) != 0) return false;
  return true;
}

}  // namespace

// Every JSON scene of scenes/ and scenes/tests (spheres, cylinders, boxes, transformed, glass,
// translucent shadows, total internal reflection), at 96×72: looped against in the BVH.
TEST(AnalyticLoop, RepositoryScenesRenderTheSameBitsEitherWay) {
  int scenes = 0;
  for (const fs::path dir :
       {fs::path(RT_SOURCE_DIR) / "scenes", fs::path(RT_SOURCE_DIR) / "scenes/tests"})
    for (const auto& entry : fs::directory_iterator(dir)) {
      if (entry.path().extension() != ".json") continue;
      SCOPED_TRACE(entry.path().string());
      std::vector<std::string> warnings;
      rt::Scene scene = rt::loadScene(entry.path(), warnings);
      scene.image.width = 96;
      scene.image.height = 72;
      const rt::RenderResult bvh = rt::render(scene, rt::EmbreeIntersector(scene, loopUpTo(0)));
      const rt::RenderResult loop =
          rt::render(scene, rt::EmbreeIntersector(scene, loopUpTo(size_t(-1))));
      EXPECT_TRUE(sameBits(bvh.image, loop.image));
      EXPECT_EQ(bvh.rays.traced(), loop.rays.traced());
      EXPECT_EQ(bvh.rays.shadow, loop.rays.shadow);
      ++scenes;
    }
  EXPECT_GE(scenes, 10);
}

// Rays aimed at a sphere's silhouette from many directions, some just inside it and some just
// outside: the loop (whose box test could wrongly cull them) and the BVH agree on every hit, its
// t and part exactly. 2,000 rays, at a sphere off the origin.
TEST(AnalyticLoop, GrazingRaysHitTheSameEitherWay) {
  rt::test::SceneBuilder b(1, 1);
  b.sphere(vec3(3.25f, -1.5f, 7.0f), 1.75f);
  const rt::Scene s = b.build();
  const rt::EmbreeIntersector bvh(s, loopUpTo(0)), loop(s, loopUpTo(1));
  int hits = 0;
  for (int i = 0; i < 2000; ++i) {
    const double a = 0.0031 * i, e = 0.0017 * i;
    const glm::dvec3 dir(std::cos(a) * std::cos(e), std::sin(e), std::sin(a) * std::cos(e));
    // a point on the silhouette seen along dir, pushed in or out by up to 2e-7 of the radius
    const glm::dvec3 side = glm::normalize(glm::cross(dir, glm::dvec3(0.3, 1, 0.2)));
    const double r = 1.75 * (1.0 + 2e-7 * ((i % 5) - 2));
    const glm::dvec3 target = glm::dvec3(3.25, -1.5, 7.0) + r * side;
    const rt::Ray ray{vec3(target - 10.0 * dir), vec3(dir)};
    rt::Hit h0, h1;
    const bool found = bvh.intersect(ray, h0);
    EXPECT_EQ(loop.intersect(ray, h1), found) << i;
    if (!found) continue;
    ++hits;
    EXPECT_EQ(h0.t, h1.t) << i;
    EXPECT_EQ(h0.kind, h1.kind);
    EXPECT_EQ(h0.prim, h1.prim);
    EXPECT_EQ(bvh.transmittance(ray), loop.transmittance(ray)) << i;
  }
  EXPECT_GT(hits, 200);  // the inner rays hit: the test sees both sides of the silhouette
}
