// The integrator's batch path (render/integrator_wavefront.cpp) against its depth-first path: a
// batch of camera rays shaded one depth at a time must give every pixel the same bits, and count
// the same rays and cuts, as each camera ray's tree traced on its own.
#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include "camera.h"
#include "embree_intersector.h"
#include "integrator.h"
#include "naive_intersector.h"
#include "scene_builder.h"

using glm::vec3;
using rt::Color;

namespace {

// Glass (Fresnel, absorbing), a mirror, a tinted sheet of triangles, a checkered floor that asks
// for ray differentials, and a point, a spot and a directional light: every path the batch path
// takes.
rt::Scene glassScene(int width, int height) {
  rt::test::SceneBuilder b(width, height);
  b.render().ambient = Color(0.05f);
  b.camera().from = vec3(0, 1.2f, 3.2f);
  b.camera().to = vec3(0, -0.2f, 0);
  rt::Material floor;
  floor.diffuse = Color(0.7f, 0.6f, 0.5f);
  floor.specular = Color(0.2f);
  floor.checker = rt::Checker{Color(0.1f, 0.2f, 0.3f), 0.25f};
  rt::Material glass;
  glass.diffuse = Color(0.0f);
  glass.specular = Color(0.6f);
  glass.transmit = Color(0.9f, 0.8f, 0.7f);
  glass.reflect = Color(0.9f);
  glass.fresnel = rt::shade::FresnelModel::Schlick;
  glass.attenuationColor = Color(0.6f, 0.8f, 0.9f);
  glass.attenuationDistance = 0.7f;
  rt::Material sheet;
  sheet.diffuse = Color(0.2f);
  sheet.transmit = Color(0.4f, 0.8f, 0.6f);
  sheet.reflect = Color(0.2f);
  rt::Material mirror;
  mirror.diffuse = Color(0.1f);
  mirror.reflect = Color(0.85f);
  b.material("floor", floor);
  b.material("glass", glass);
  b.material("sheet", sheet);
  b.material("mirror", mirror);
  b.plane(vec3(0, -0.6f, 0), vec3(0, 1, 0), "floor");
  b.sphere(vec3(-0.35f, 0.0f, 0.3f), 0.55f, "glass");
  b.sphere(vec3(0.25f, -0.1f, 0.45f), 0.3f, "glass");  // inside the first one in part
  b.sphere(vec3(0.8f, 0.0f, -0.6f), 0.45f, "mirror");
  b.mesh(rt::test::bumpyGrid(12, 0.9f), "sheet");
  b.light(rt::PointLight{vec3(1, 4, 2), Color(1.0f), vec3(1, 0, 0.05f)});
  b.light(rt::SpotLight{rt::PointLight{vec3(-2, 3, 1), Color(0.8f)},
                        glm::normalize(vec3(2, -3, -1)), 0.95f, 0.8f});
  b.light(rt::DirectionalLight{glm::normalize(vec3(-0.5f, -2, -1)), Color(0.4f)});
  return b.build();
}

std::vector<rt::Ray> cameraRays(const rt::Scene& s) {
  const rt::PinholeCamera camera(s.camera, s.image.width, s.image.height);
  std::vector<rt::Ray> rays;
  for (int y = 0; y < s.image.height; ++y)
    for (int x = 0; x < s.image.width; ++x) rays.push_back(camera.ray(x + 0.5, y + 0.5));
  return rays;
}

bool sameBits(const Color& a, const Color& b) { return std::memcmp(&a, &b, sizeof(Color)) == 0; }

struct Outcome {
  size_t pixels = 0, differ = 0;
  rt::RayCounters batched, alone;
};

// The camera rays of `s` in one batch through the batch path, and each through the depth-first
// path, in reverse order.
Outcome compare(const rt::Scene& s, const rt::Intersector& intersector) {
  const std::vector<rt::Ray> rays = cameraRays(s);
  std::vector<rt::Hit> hits(rays.size());
  intersector.intersectCoherent(rays, hits);
  const rt::WhittedIntegrator integrator(s, intersector);
  Outcome o;
  std::vector<Color> batch(rays.size());
  integrator.shadeCameraRays(rays, hits, batch, o.batched);
  o.pixels = rays.size();
  for (size_t i = rays.size(); i-- > 0;)
    o.differ += !sameBits(integrator.shadeCameraRay(rays[i], hits[i], o.alone), batch[i]);
  return o;
}

void expectSameCounts(const rt::RayCounters& a, const rt::RayCounters& b) {
  EXPECT_EQ(a.camera, b.camera);
  EXPECT_EQ(a.shadow, b.shadow);
  EXPECT_EQ(a.reflection, b.reflection);
  EXPECT_EQ(a.refraction, b.refraction);
  EXPECT_EQ(a.cutByDepth, b.cutByDepth);
  EXPECT_EQ(a.cutByWeight, b.cutByWeight);
  EXPECT_EQ(a.cutByBudget, b.cutByBudget);
}

TEST(Wavefront, ATilesBatchGivesTheDepthFirstBits) {
  const rt::Scene s = glassScene(16, 16);  // one tile's batch
  const rt::EmbreeIntersector embree(s);
  const Outcome o = compare(s, embree);
  EXPECT_EQ(o.differ, 0u) << "of " << o.pixels;
  expectSameCounts(o.batched, o.alone);
  // The trees are deep and bushy: rays of both kinds at several depths, cut by depth and weight.
  EXPECT_GT(o.batched.reflection, o.pixels);
  EXPECT_GT(o.batched.refraction, o.pixels / 2);
  EXPECT_GT(o.batched.cutByDepth + o.batched.cutByWeight, 0u);
}

TEST(Wavefront, TheRayBudgetCutsTheSameRays) {
  rt::Scene s = glassScene(16, 16);
  s.render.rayBudget = 9;
  s.render.maxDepth = 30;
  const rt::EmbreeIntersector embree(s);
  const Outcome o = compare(s, embree);
  EXPECT_EQ(o.differ, 0u) << "of " << o.pixels;
  expectSameCounts(o.batched, o.alone);
  EXPECT_GT(o.batched.cutByBudget, o.pixels / 4);
}

// More waiting rays than the batch holds: the hits past the limit trace their children depth
// first at once, and the pixels keep their bits.
TEST(Wavefront, ABatchPastItsLimitKeepsTheBits) {
  rt::Scene once = glassScene(96, 72);
  once.render.maxDepth = 1;  // every reflected and refracted ray counted is of depth 1
  const rt::EmbreeIntersector onceEmbree(once);
  const Outcome first = compare(once, onceEmbree);
  EXPECT_GT(first.batched.reflection + first.batched.refraction,
            rt::WhittedIntegrator::kMaxWaitingRays);
  EXPECT_EQ(first.differ, 0u) << "of " << first.pixels;
  expectSameCounts(first.batched, first.alone);
  const rt::Scene s = glassScene(96, 72);
  const rt::EmbreeIntersector embree(s);
  const Outcome o = compare(s, embree);
  EXPECT_GT(o.batched.reflection + o.batched.refraction,
            2 * rt::WhittedIntegrator::kMaxWaitingRays);
  EXPECT_EQ(o.differ, 0u) << "of " << o.pixels;
  expectSameCounts(o.batched, o.alone);
}

// The spheres tested in a loop beside the BVH, eight rays at a time in the batches.
TEST(Wavefront, LoopedSpheresGiveTheDepthFirstBits) {
  const rt::Scene s = glassScene(32, 24);
  rt::EmbreeOptions options;
  options.analyticLoopUpTo = 8;
  const rt::EmbreeIntersector embree(s, options);
  const Outcome o = compare(s, embree);
  EXPECT_EQ(o.differ, 0u) << "of " << o.pixels;
  expectSameCounts(o.batched, o.alone);
  EXPECT_GT(o.batched.refraction, o.pixels / 2);
}

// With AVX2's kernels Embree splits a 16-wide packet in two and calls the sphere callbacks with
// eight rays: the same bits.
TEST(Wavefront, EightWideKernelsGiveTheDepthFirstBits) {
  const rt::Scene s = glassScene(32, 24);
  for (size_t loopUpTo : {size_t(0), size_t(8)}) {
    rt::EmbreeOptions options;
    options.maxIsa = "avx2";
    options.analyticLoopUpTo = loopUpTo;
    const rt::EmbreeIntersector embree(s, options);
    const Outcome o = compare(s, embree);
    EXPECT_EQ(o.differ, 0u) << "of " << o.pixels << ", loop up to " << loopUpTo;
    expectSameCounts(o.batched, o.alone);
  }
}

// A backend without batch calls of its own takes the interface's defaults, one ray at a time.
TEST(Wavefront, TheNaiveBackendGivesTheDepthFirstBitsToo) {
  const rt::Scene s = glassScene(12, 10);
  const rt::NaiveIntersector naive(s);
  const Outcome o = compare(s, naive);
  EXPECT_EQ(o.differ, 0u) << "of " << o.pixels;
  expectSameCounts(o.batched, o.alone);
  EXPECT_GT(o.batched.refraction, 0u);
}

// Embree's batch calls (16-wide packets, no coherence promised) answer as its single-ray calls on
// the secondary rays and the shadow rays of a render.
TEST(Wavefront, EmbreeBatchCallsAnswerAsSingleRays) {
  const rt::Scene s = glassScene(48, 36);
  const rt::EmbreeIntersector embree(s);
  std::vector<rt::Ray> rays = cameraRays(s);
  // Rays scattered over the scene from the floor's hits: the incoherent batches the renderer
  // makes at depth 1 and below.
  std::vector<rt::Ray> scattered, shadow;
  for (size_t i = 0; i < rays.size(); ++i) {
    const float u = float(i % 97) / 97.0f, v = float(i % 89) / 89.0f;
    scattered.push_back({vec3(4.0f * u - 2.0f, -0.55f, 3.0f * v - 1.5f),
                         vec3(std::cos(40.0f * u), 0.3f + v, std::sin(40.0f * u))});
    shadow.push_back({scattered.back().origin, vec3(1, 4, 2) - scattered.back().origin, 1.0f});
  }
  std::vector<rt::Hit> batch(scattered.size());
  embree.intersectBatch(scattered, batch);
  std::vector<Color> passed(shadow.size());
  embree.transmittanceBatch(shadow, passed);
  size_t hits = 0, closestDiffer = 0, shadowDiffer = 0, partial = 0;
  for (size_t i = 0; i < scattered.size(); ++i) {
    rt::Hit one;
    embree.intersect(scattered[i], one);
    hits += one.found();
    closestDiffer +=
        !(one.kind == batch[i].kind && one.shape == batch[i].shape && one.prim == batch[i].prim &&
          std::memcmp(&one.t, &batch[i].t, 4) == 0 && one.u == batch[i].u && one.v == batch[i].v);
    const Color c = embree.transmittance(shadow[i]);
    shadowDiffer += !sameBits(c, passed[i]);
    partial += c != Color(0.0f) && c != Color(1.0f);
  }
  EXPECT_GT(hits, scattered.size() / 4);
  EXPECT_GT(partial, 0u);  // some cross the glass or the sheet
  EXPECT_EQ(closestDiffer, 0u) << "of " << scattered.size();
  EXPECT_EQ(shadowDiffer, 0u) << "of " << shadow.size();
}

}  // namespace
