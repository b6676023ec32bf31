// Few analytic shapes tested in a loop beside Embree's BVH (EmbreeOptions::analyticLoopUpTo)
// against the same shapes as Embree user geometry: the same routine on the same interval, so
// every repository scene must render the same bits, with the same ray counts, either way; and
// the loop's box prefilter must keep every hit of rays that graze a shape's box.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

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
  std::vector<rt::Ray> rays;
  for (int i = 0; i < 2000; ++i) {
    const double a = 0.0031 * i, e = 0.0017 * i;
    const glm::dvec3 dir(std::cos(a) * std::cos(e), std::sin(e), std::sin(a) * std::cos(e));
    // a point on the silhouette seen along dir, pushed in or out by up to 2e-7 of the radius
    const glm::dvec3 side = glm::normalize(glm::cross(dir, glm::dvec3(0.3, 1, 0.2)));
    const double r = 1.75 * (1.0 + 2e-7 * ((i % 5) - 2));
    const glm::dvec3 target = glm::dvec3(3.25, -1.5, 7.0) + r * side;
    const rt::Ray ray{vec3(target - 10.0 * dir), vec3(dir)};
    rays.push_back(ray);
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
  // In packets the loop meets the sphere without its box first: the same hits.
  std::vector<rt::Hit> single(rays.size()), batch(rays.size());
  bvh.intersectBatch(rays, single);
  loop.intersectBatch(rays, batch);
  for (size_t i = 0; i < rays.size(); ++i) {
    ASSERT_EQ(single[i].found(), batch[i].found()) << i;
    EXPECT_EQ(single[i].t, batch[i].t) << i;
  }
}

// Packets meet the spheres eight rays at a time (sphere_intersect_lanes.h), looped or in the BVH,
// the scalar routine's float operations in SIMD lanes: twelve spheres (one transformed, so tested
// ray by ray; glass and opaque), rays from all over, from just inside and just outside each
// surface, leaving and entering, tangent and not, whole and cut short. Every closest hit (t to the
// bit, shape, part) and every transmittance, in batches and one by one, as in the BVH.
TEST(AnalyticLoop, SphereLanesKeepTheScalarRoutinesBits) {
  rt::test::SceneBuilder b(1, 1);
  rt::Material glass;
  glass.transmit = rt::Color(0.8f, 0.6f, 0.4f);
  b.material("glass", glass);
  std::vector<glm::dvec3> centres;
  std::vector<double> radii;
  for (int i = 0; i < 12; ++i) {
    const glm::dvec3 c(3.1 * std::sin(1.7 * i), 1.3 * std::cos(2.3 * i),
                       -6.0 + 2.9 * std::cos(1.1 * i));
    const double r = 0.3 + 0.07 * (i % 5);
    centres.push_back(c);
    radii.push_back(r);
    if (i == 7)
      b.sphere(vec3(0), 1.0f, "default",
               rt::AffineTransform(glm::translate(glm::dmat4(1), c) *
                                   glm::scale(glm::dmat4(1), glm::dvec3(r, 0.7 * r, r))));
    else
      b.sphere(vec3(c), float(r), i % 3 == 0 ? "glass" : "default");
  }
  const rt::Scene s = b.build();
  const rt::EmbreeIntersector bvh(s, loopUpTo(0)), loop(s, loopUpTo(16));
  std::vector<rt::Ray> rays;
  for (int i = 0; i < 4000; ++i) {  // from all over the scene, in all directions
    const double u = 0.61803398875 * i, v = 0.41421356237 * i;
    const glm::dvec3 o(8.0 * (u - std::floor(u)) - 4.0, 4.0 * (v - std::floor(v)) - 2.0,
                       -10.0 + 8.0 * std::fmod(0.7548776662 * i, 1.0));
    const glm::dvec3 d(std::cos(0.37 * i), std::sin(0.21 * i), std::cos(0.13 * i + 1.0));
    rays.push_back({vec3(o), vec3(d)});
    rays.push_back({vec3(o), vec3(d), 2.5f});  // shorter segments: shadow rays that stop short
  }
  for (size_t k = 0; k < centres.size(); ++k)
    for (int i = 0; i < 400; ++i) {  // from just off each surface
      const double a = 0.37 * i, e = 0.23 * i;
      const glm::dvec3 n(std::cos(a) * std::cos(e), std::sin(e), std::sin(a) * std::cos(e));
      const glm::dvec3 t = glm::normalize(glm::cross(n, glm::dvec3(0.3, 1, 0.2)));
      const double off = 1.0 + 1e-7 * ((i % 7) - 3);
      const glm::dvec3 o = centres[k] + radii[k] * off * n;
      const glm::dvec3 d = i % 4 == 0 ? n : i % 4 == 1 ? -n : i % 4 == 2 ? t : t + 0.01 * n;
      rays.push_back({vec3(o), vec3(d)});
    }
  rays.resize(rays.size() - 5);  // a last packet of 11: lanes past the rays repeat the last one
  // Batches through the loop, and through the BVH, whose user geometry takes a packet's rays
  // eight at a time too.
  std::vector<rt::Hit> batch(rays.size()), bvhBatch(rays.size());
  std::vector<rt::Color> passed(rays.size()), bvhPassed(rays.size());
  loop.intersectBatch(rays, batch);
  loop.transmittanceBatch(rays, passed);
  bvh.intersectBatch(rays, bvhBatch);
  bvh.transmittanceBatch(rays, bvhPassed);
  size_t hits = 0, partial = 0, inside = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    rt::Hit h0, h1;
    const bool found = bvh.intersect(rays[i], h0);
    ASSERT_EQ(loop.intersect(rays[i], h1), found) << i;
    ASSERT_EQ(batch[i].found(), found) << i;
    ASSERT_EQ(bvhBatch[i].found(), found) << i;
    const rt::Color c0 = bvh.transmittance(rays[i]), c1 = loop.transmittance(rays[i]);
    EXPECT_EQ(std::memcmp(&c0, &c1, sizeof c0), 0) << i;
    EXPECT_EQ(std::memcmp(&c0, &passed[i], sizeof c0), 0) << i;
    EXPECT_EQ(std::memcmp(&c0, &bvhPassed[i], sizeof c0), 0) << i;
    partial += c0 != rt::Color(0.0f) && c0 != rt::Color(1.0f);
    if (!found) continue;
    ++hits;
    for (const rt::Hit& h : {h1, batch[i], bvhBatch[i]}) {
      EXPECT_EQ(std::memcmp(&h0.t, &h.t, sizeof(float)), 0) << i;
      EXPECT_EQ(h0.shape, h.shape) << i;
      EXPECT_EQ(h0.prim, h.prim) << i;
    }
    const rt::Sphere& sp = s.spheres[h0.shape];
    inside +=
        sp.transform == rt::kNoTransform && glm::length(rays[i].origin - sp.center) < sp.radius;
  }
  // A batch of one ray takes the scalar routine.
  for (size_t i = 0; i < 64; ++i) {
    rt::Hit one, lone;
    bvh.intersect(rays[i], one);
    loop.intersectBatch(std::span(rays).subspan(i, 1), std::span(&lone, 1));
    EXPECT_EQ(std::memcmp(&one.t, &lone.t, sizeof(float)), 0) << i;
  }
  std::printf("%zu rays, %zu hits (%zu from inside), %zu partly shadowed\n", rays.size(), hits,
              inside, partial);
  EXPECT_GT(hits, rays.size() / 5);
  EXPECT_GT(inside, 500u);  // the inside rescue's lanes
  EXPECT_GT(partial, 100u);
}
