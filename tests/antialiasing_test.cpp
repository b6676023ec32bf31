// Stratified and adaptive supersampling against coverage computed by hand.
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "embree_intersector.h"
#include "renderer.h"
#include "scene_loader.h"

using glm::vec3;
using rt::Color;

namespace {

// A 1×1 camera at the origin looking down −z with a 90° field: pixel x ∈ [0, 1] sees direction
// (2x − 1, ·, −1). An emissive quad at z = −1 covers directions with x < edge.
rt::Scene halfCovered(float edgeInPixel) {
  rt::Scene s;
  s.image.width = s.image.height = 1;
  s.camera.from = vec3(0);
  s.camera.to = vec3(0, 0, -1);
  s.camera.fovY = 90.0f;
  s.materials.push_back(rt::Material{});
  s.materialNames.push_back("default");
  rt::Material glow;
  glow.diffuse = Color(0.0f);
  glow.emission = Color(1.0f, 2.0f, 4.0f);
  s.materials.push_back(glow);
  s.materialNames.push_back("glow");
  const float x = 2.0f * edgeInPixel - 1.0f;
  rt::TriangleMesh quad;
  quad.name = "quad";
  quad.positions = {vec3(-10, -10, -1), vec3(x, -10, -1), vec3(x, 10, -1), vec3(-10, 10, -1)};
  quad.triangles = {glm::uvec3(0, 1, 2), glm::uvec3(0, 2, 3)};
  quad.material = 1;
  s.meshes.push_back(quad);
  return s;
}

rt::RenderResult renderScene(const rt::Scene& s) {
  const rt::EmbreeIntersector intersector(s);
  return rt::render(s, intersector);
}

rt::Scene defaultScene(int width, int height) {
  std::vector<std::string> warnings;
  rt::Scene s = rt::loadScene(std::string(RT_SOURCE_DIR) + "/scenes/whitted.json", warnings);
  s.image.width = width;
  s.image.height = height;
  return s;
}

}  // namespace

TEST(Stratified, SixteenSamplesSplitAtTheStrataLineGiveExactlyHalf) {
  rt::Scene s = halfCovered(0.5f);  // the edge on the line between the 4×4 grid's 2nd and 3rd column
  s.image.spp = 16;
  const rt::RenderResult r = renderScene(s);
  EXPECT_EQ(r.rays.camera, 16u);
  const Color expected = 0.5f * s.materials[1].emission;
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(r.image.at(0, 0)[c], expected[c], 1e-6f);
}

// The same half-covered pixel turned a quarter: a horizontal edge through the centre.
rt::Scene topHalfCovered() {
  rt::Scene s = halfCovered(0.5f);
  for (auto& p : s.meshes[0].positions) p = vec3(p.y, -p.x, p.z);  // the quad now covers y > 0: the top half
  return s;
}

TEST(Stratified, SampleCountsThatAreNotSquaresStillCoverThePixel) {
  for (int spp : {2, 3, 5, 8}) {
    const int grid = int(std::ceil(std::sqrt(double(spp))));
    for (bool horizontal : {false, true}) {
      rt::Scene s = horizontal ? topHalfCovered() : halfCovered(0.5f);
      s.image.spp = spp;
      const float covered = renderScene(s).image.at(0, 0).x / s.materials[1].emission.x;
      // Two samples sit in opposite strata, one in each half: exact (row-order strata put both in
      // the top half and saw 0 for the horizontal edge). Otherwise the columns (rows) hold
      // ⌈N/g⌉ or ⌊N/g⌋ samples each and the straddled ones are jittered: within 0.3 of 0.5 for
      // these N, where a row-order choice could miss a whole half.
      if (spp == 2) {
        EXPECT_FLOAT_EQ(covered, 0.5f) << "spp 2, horizontal " << horizontal;
      }
      EXPECT_NEAR(covered, 0.5f, 0.3f) << "spp " << spp << ", grid " << grid << ", horizontal " << horizontal;
    }
  }
}

TEST(Stratified, JitterEstimatesAnOffGridEdge) {
  rt::Scene s = halfCovered(0.3f);
  s.image.spp = 1024;  // 32 columns: coverage 0.3 lies inside column 9, within 1/32 of exact
  const Color pixel = renderScene(s).image.at(0, 0);
  EXPECT_NEAR(pixel.x / s.materials[1].emission.x, 0.3f, 1.0f / 32.0f);
}

TEST(Stratified, AUniformImageStaysExact) {
  rt::Scene s = halfCovered(0.5f);
  s.meshes.clear();
  s.render.background = Color(0.25f, 0.5f, 0.75f);
  s.image.spp = 9;
  EXPECT_EQ(renderScene(s).image.at(0, 0), s.render.background);
}

TEST(Adaptive, SplitsDownToTheFinestLatticeAlongAnEdge) {
  // Edge at x = 0.3; lattice columns at multiples of 1/8 at depth 3. Fully covered columns
  // [0, 0.25], a leaf [0.25, 0.375] whose corners straddle the edge (mean 0.5), the rest dark:
  // the estimate is 0.25 + 0.125·0.5 = 0.3125.
  rt::Scene s = halfCovered(0.3f);
  s.image.aa = rt::Antialiasing::Adaptive;
  s.image.aaDepth = 3;
  s.image.aaThreshold = 0.1f;
  const rt::RenderResult r = renderScene(s);
  const Color expected = 0.3125f * s.materials[1].emission;
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(r.image.at(0, 0)[c], expected[c], 1e-6f);
  EXPECT_LE(r.rays.camera, 81u);  // (2^3 + 1)² at most
  EXPECT_GT(r.rays.camera, 4u);   // it did split
}

TEST(Adaptive, AUniformPixelTakesOnlyItsCorners) {
  rt::Scene s = halfCovered(2.0f);  // the quad covers the whole view
  s.image.aa = rt::Antialiasing::Adaptive;
  const rt::RenderResult r = renderScene(s);
  EXPECT_EQ(r.rays.camera, 4u);
  EXPECT_EQ(r.image.at(0, 0), s.materials[1].emission);
}

TEST(Adaptive, NoPixelExceedsItsSampleBudget) {
  rt::Scene s = defaultScene(64, 48);
  s.image.aa = rt::Antialiasing::Adaptive;
  s.image.aaDepth = 2;
  s.image.aaThreshold = 0.0f;  // split everywhere it can: every pixel reaches the bound
  const rt::RenderResult r = renderScene(s);
  // Each pixel traces at most (2^D + 1)² − 4 fine samples, plus its tile's corner lattice.
  const uint64_t pixels = 64 * 48, lattice = 4 * 3 * 17 * 17;
  EXPECT_LE(r.rays.camera, pixels * (25 - 4) + lattice);
}

namespace {
rt::Framebuffer withThreads(const rt::Scene& s, int threads) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
  return renderScene(s).image;
}
}  // namespace

TEST(Antialiasing, OneAndTwoThreadsGiveIdenticalImages) {
  for (auto aa : {rt::Antialiasing::Stratified, rt::Antialiasing::Adaptive}) {
    rt::Scene s = defaultScene(80, 60);
    s.image.aa = aa;
    s.image.spp = 4;
    const rt::Framebuffer one = withThreads(s, 1), two = withThreads(s, 2);
    ASSERT_EQ(one.pixels.size(), two.pixels.size());
    EXPECT_EQ(0, std::memcmp(one.pixels.data(), two.pixels.data(), one.pixels.size() * sizeof(Color)));
  }
}

TEST(Antialiasing, SupersamplingChangesEdgesButNotFlatAreas) {
  rt::Scene s = defaultScene(80, 60);
  const rt::Framebuffer single = renderScene(s).image;
  s.image.spp = 16;
  const rt::Framebuffer many = renderScene(s).image;
  s.image.aa = rt::Antialiasing::Adaptive;
  const rt::Framebuffer adaptive = renderScene(s).image;
  int changed = 0;
  for (size_t i = 0; i < single.pixels.size(); ++i) changed += single.pixels[i] != many.pixels[i];
  EXPECT_GT(changed, 100);
  // Sky at the top centre is flat: every method gives the background (16 float additions round
  // by a few ULP; the adaptive mean of four equal corners is exact).
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(many.at(40, 2)[c], s.render.background[c], 1e-6f);
  EXPECT_EQ(adaptive.at(40, 2), s.render.background);
}
