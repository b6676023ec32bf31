// The per-camera-ray ray budget (render/ray_budget.h): the split rule's arithmetic, the bound it
// proves, and that which rays it cuts does not depend on the order rays are traced.
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "camera.h"
#include "command_line.h"
#include "embree_intersector.h"
#include "integrator.h"
#include "ray_budget.h"
#include "ray_tree_report.h"
#include "renderer.h"
#include "scene_builder.h"
#include "scene_loader.h"

using glm::vec3;
using rt::ChildShares;
using rt::Color;
using rt::splitRayBudget;

namespace {

void expectShares(const ChildShares& s, uint64_t reflected, uint64_t refracted) {
  EXPECT_EQ(s.reflected, reflected);
  EXPECT_EQ(s.refracted, refracted);
}

TEST(RayBudgetSplit, BothChildrenGetTheirCostAndTheRestByWeight) {
  // R = 100, need 3: 94 spare split 1:3 → reflected 3 + floor(94/4) = 26, refracted the rest.
  expectShares(splitRayBudget(100, 3, 1, 3), 26, 74);
  // Equal weights: the reflected child's half rounds down.
  expectShares(splitRayBudget(11, 3, 5, 5), 5, 6);
  // Exactly 2·need: each its cost, nothing spare.
  expectShares(splitRayBudget(6, 3, 1, 1000), 3, 3);
}

TEST(RayBudgetSplit, TooLittleForBothGoesWhollyToTheHeavierChild) {
  expectShares(splitRayBudget(5, 3, 9, 2), 5, 0);
  expectShares(splitRayBudget(5, 3, 2, 9), 0, 5);
  expectShares(splitRayBudget(5, 3, 4, 4), 0, 5);  // equal: the refracted one
}

TEST(RayBudgetSplit, OneChildTakesAllOrNothing) {
  expectShares(splitRayBudget(7, 3, 1, 0), 7, 0);
  expectShares(splitRayBudget(7, 3, 0, 1), 0, 7);
  expectShares(splitRayBudget(2, 3, 1, 1), 0, 0);  // less than one child's cost
  expectShares(splitRayBudget(9, 3, 0, 0), 0, 0);  // no child wanted
}

TEST(RayBudgetSplit, SharesNeverExceedTheRemainderAndEachTracedChildCanPay) {
  const uint64_t weights[] = {1, 2, 3, 65536, 65537, (uint64_t(1) << 32) + 1};
  for (uint64_t need : {1u, 2u, 3u, 17u})
    for (uint64_t r : {uint64_t(0), uint64_t(1), uint64_t(5), uint64_t(33), uint64_t(1000),
                       (uint64_t(1) << 31) - 1})
      for (uint64_t a : weights)
        for (uint64_t b : weights) {
          const ChildShares s = splitRayBudget(r, need, a, b);
          EXPECT_LE(s.reflected + s.refracted, r);
          EXPECT_TRUE(s.reflected == 0 || s.reflected >= need);
          EXPECT_TRUE(s.refracted == 0 || s.refracted >= need);
          if (r >= 2 * need) {
            EXPECT_EQ(s.reflected + s.refracted, r);  // nothing wasted
          }
        }
}

TEST(RayBudgetSplit, WeightsAreQuantisedExactlyAndNeverZero) {
  EXPECT_EQ(rt::budgetSplitWeight(Color(0.0f)), 1u);
  EXPECT_EQ(rt::budgetSplitWeight(Color(1.0f, 0.5f, 0.25f)), 65537u);
  EXPECT_EQ(rt::budgetSplitWeight(Color(0.0f, 0.5f, 0.0f)), 32769u);
  EXPECT_EQ(rt::budgetSplitWeight(Color(3e38f)), (uint64_t(1) << 32) + 1);  // clamped
}

// Two nested spheres, each with k_r = k_t = 1 (no Fresnel), seen from between them with
// min_weight 0 and max_depth 256: every hit spawns two children of weight 1, so only the budget
// ends the tree. One light, so a hit costs at most 2 rays.
rt::Scene unboundedTree(int width, int height, int budget) {
  rt::test::SceneBuilder b(width, height);
  rt::Material m;
  m.diffuse = Color(0.2f);
  m.reflect = Color(1.0f);
  m.transmit = Color(1.0f);
  m.ior = 1.5f;
  m.fresnel = rt::shade::FresnelModel::None;
  b.material("both", m);
  b.sphere(vec3(0, 0, 0), 1.0f, "both");
  b.sphere(vec3(0, 0, 0), 10.0f, "both");
  b.light(rt::PointLight{.position = vec3(0, 3, 5), .intensity = Color(1.0f)});
  b.camera().from = vec3(0, 0, 5);
  b.camera().to = vec3(0, 0, 0);
  b.render().maxDepth = rt::kMaxDepth;
  b.render().minWeight = 0.0f;
  b.render().rayBudget = budget;
  return b.build();
}

TEST(RayBudget, AnUnboundedTreeStopsWithinTheBudgetPerCameraRay) {
  for (int budget : {1, 2, 7, 64, 1000}) {
    const rt::Scene s = unboundedTree(16, 12, budget);
    const rt::EmbreeIntersector intersector(s);
    const rt::RayCounters rays = rt::render(s, intersector).rays;
    const uint64_t perCameraRay = std::max<uint64_t>(uint64_t(budget), 2);  // 1 + one light
    EXPECT_EQ(rays.camera, 16u * 12u);
    EXPECT_LE(rays.traced(), perCameraRay * rays.camera) << "budget " << budget;
    EXPECT_GT(rays.cutByBudget, 0u) << "budget " << budget;
    EXPECT_EQ(rays.cutByDepth, 0u);
    EXPECT_EQ(rays.cutByWeight, 0u);
    // The trees do grow past the camera ray and its shadow ray. (A share handed to a child that
    // misses is not passed on to its siblings, which would make cuts depend on order: half of
    // each outer-sphere hit's remainder goes to a refracted ray that leaves the scene.)
    if (budget >= 64) {
      EXPECT_GT(rays.traced(), 8 * rays.camera);
    }
  }
}

TEST(RayBudget, BatchedAndOneAtATimeShadingCutTheSameRays) {
  const rt::Scene s = unboundedTree(8, 6, 300);
  const rt::EmbreeIntersector intersector(s);
  const rt::PinholeCamera camera(s.camera, s.image.width, s.image.height);
  std::vector<rt::Ray> rays;
  for (int y = 0; y < s.image.height; ++y)
    for (int x = 0; x < s.image.width; ++x) rays.push_back(camera.ray(x + 0.5, y + 0.5));
  std::vector<rt::Hit> hits(rays.size());
  intersector.intersectCoherent(rays, hits);
  const rt::WhittedIntegrator integrator(s, intersector);

  rt::RayCounters batched, single;
  std::vector<Color> batch(rays.size());
  integrator.shadeCameraRays(rays, hits, batch, batched);
  // One at a time, last ray first: a different order of the same trees.
  for (size_t i = rays.size(); i-- > 0;) {
    const Color c = integrator.shadeCameraRay(rays[i], hits[i], single);
    EXPECT_EQ(c, batch[i]) << "ray " << i;
  }
  EXPECT_GT(batched.cutByBudget, 0u);
  EXPECT_EQ(single.camera, batched.camera);
  EXPECT_EQ(single.shadow, batched.shadow);
  EXPECT_EQ(single.reflection, batched.reflection);
  EXPECT_EQ(single.refraction, batched.refraction);
  EXPECT_EQ(single.cutByBudget, batched.cutByBudget);
  EXPECT_EQ(single.cutByDepth, batched.cutByDepth);
  EXPECT_EQ(single.cutByWeight, batched.cutByWeight);
}

TEST(RayBudget, EveryRayCountsAgainstItsOwnCameraRayOnly) {
  // The per-pixel counts of a whole render equal those of each pixel traced alone: no ray's
  // share depends on what its neighbours traced.
  const rt::Scene s = unboundedTree(4, 3, 50);
  const rt::EmbreeIntersector intersector(s);
  const rt::RayCounters whole = rt::render(s, intersector).rays;
  uint64_t traced = 0, cut = 0;
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 4; ++x) {
      Color pixel;
      const std::vector<rt::RayRecord> log = rt::tracePixel(s, intersector, x, y, pixel);
      for (const rt::RayRecord& r : log) (r.cutByBudget ? cut : traced) += 1;
    }
  EXPECT_EQ(whole.traced(), traced);
  EXPECT_EQ(whole.cutByBudget, cut);
}

TEST(RayBudget, ThePixelReportShowsTheCut) {
  const rt::Scene s = unboundedTree(8, 6, 5);
  const rt::EmbreeIntersector intersector(s);
  Color pixel;
  const std::vector<rt::RayRecord> log = rt::tracePixel(s, intersector, 4, 3, pixel);
  std::FILE* out = std::tmpfile();
  ASSERT_NE(out, nullptr);
  rt::printRayTree(out, s, 4, 3, log, pixel);
  std::rewind(out);
  std::string text;
  for (int ch; (ch = std::fgetc(out)) != EOF;) text += char(ch);
  std::fclose(out);
  // Budget 5, one light: the camera ray hits the inner sphere's lit front and spends 2; its two
  // children cannot both have 2 of the 3 left, so the refracted one (equal weights) takes them.
  // It meets the lit back from inside, spends 2 and has 1 left: both its children are cut.
  EXPECT_NE(text.find("from 4 rays"), std::string::npos) << text;
  EXPECT_NE(text.find("reflection depth 1 cut by the ray budget: 3 rays left, a ray may cost 2"),
            std::string::npos)
      << text;
}

TEST(RayBudget, TheDefaultCutsNothingInTheWhittedScene) {
  std::vector<std::string> warnings;
  rt::Scene s = rt::loadScene(std::string(RT_SOURCE_DIR) + "/scenes/whitted.json", warnings);
  EXPECT_EQ(s.render.rayBudget, rt::kDefaultRayBudget);
  s.image.width = 160;
  s.image.height = 120;
  const rt::EmbreeIntersector intersector(s);
  const rt::RayCounters rays = rt::render(s, intersector).rays;
  EXPECT_GT(rays.cutByWeight, 0u);  // its trees are deep enough to reach the weight cut
  EXPECT_EQ(rays.cutByBudget, 0u);
}

TEST(RayBudget, TheCommandLineOverridesTheSceneWithinItsRange) {
  auto parse = [](std::vector<std::string> args, std::optional<int>* status = nullptr) {
    auto line = std::make_unique<rt::CommandLine>();
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    const std::optional<int> s = line->parse(int(argv.size()), argv.data());
    if (status) *status = s;
    return line;
  };
  const auto line = parse({"rt", "render", "scene.json", "--ray-budget", "77"});
  rt::Scene scene;
  line->render().overrides.applyTo(scene);
  EXPECT_EQ(scene.render.rayBudget, 77);
  for (const char* bad : {"0", "1073741825", "-3", "many"}) {
    std::optional<int> status;
    testing::internal::CaptureStderr();
    testing::internal::CaptureStdout();
    parse({"rt", "render", "scene.json", "--ray-budget", bad}, &status);
    testing::internal::GetCapturedStdout();
    testing::internal::GetCapturedStderr();
    EXPECT_EQ(status, std::optional<int>(2)) << bad;
  }
}

}  // namespace
