// Stratified and adaptive supersampling against coverage computed by hand.
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "camera.h"
#include "embree_intersector.h"
#include "renderer.h"
#include "scene_builder.h"
#include "scene_loader.h"

using glm::vec3;
using rt::Color;

namespace {

// A 1×1 camera at the origin looking down −z with a 90° field: pixel x ∈ [0, 1] sees direction
// (2x − 1, ·, −1). An emissive quad at z = −1 covers directions with x < edge.
rt::Scene halfCovered(float edgeInPixel) {
  rt::test::SceneBuilder b(1, 1);
  b.camera().from = vec3(0);
  b.camera().to = vec3(0, 0, -1);
  b.camera().fovY = 90.0f;
  rt::Material glow;
  glow.diffuse = Color(0.0f);
  glow.emission = Color(1.0f, 2.0f, 4.0f);
  b.material("glow", glow);  // material 1: the tests read its emission
  const float x = 2.0f * edgeInPixel - 1.0f;
  rt::TriangleMesh quad;
  quad.name = "quad";
  quad.positions = {vec3(-10, -10, -1), vec3(x, -10, -1), vec3(x, 10, -1), vec3(-10, 10, -1)};
  quad.triangles = {glm::uvec3(0, 1, 2), glm::uvec3(0, 2, 3)};
  b.mesh(quad, "glow");
  return b.build();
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
  // the edge on the line between the 4×4 grid's 2nd and 3rd column
  rt::Scene s = halfCovered(0.5f);
  s.image.spp = 16;
  const rt::RenderResult r = renderScene(s);
  EXPECT_EQ(r.rays.camera, 16u);
  const Color expected = 0.5f * s.materials[1].emission;
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(r.image.at(0, 0)[c], expected[c], 1e-6f);
}

// The same half-covered pixel turned a quarter: a horizontal edge through the centre.
rt::Scene topHalfCovered() {
  rt::Scene s = halfCovered(0.5f);
  // the quad now covers y > 0: the top half
  for (auto& p : s.meshes[0].positions) p = vec3(p.y, -p.x, p.z);
  return s;
}

// The samples of a pixel in its covered half, as the strata lie: sample s sits in column s mod g
// and row (⌊s/g⌋ + s mod g) mod g of the g × g grid (renderer.cpp's Latin order). A stratum wholly
// on the covered side (x < 1/2, or the top half) counts for sure, one the edge runs through may go
// either way with its jitter: the count lies in [sure, sure + straddling].
struct CoverageCount {
  int sure = 0, straddling = 0;
};

CoverageCount coveredStrata(int spp, bool horizontal) {
  const int g = int(std::ceil(std::sqrt(double(spp))));
  CoverageCount c;
  for (int s = 0; s < spp; ++s) {
    const int column = s % g, row = (s / g + column) % g;
    const int cell = horizontal ? row : column;  // rows count from the top, columns from the left
    if (2 * (cell + 1) <= g)
      ++c.sure;  // the stratum ends at or before 1/2
    else if (2 * cell < g)
      ++c.straddling;  // it starts before 1/2 and ends after
  }
  return c;
}

TEST(Stratified, SampleCountsThatAreNotSquaresStillCoverThePixel) {
  for (int spp : {2, 3, 5, 8}) {
    for (bool horizontal : {false, true}) {
      SCOPED_TRACE(testing::Message() << "spp " << spp << ", horizontal " << horizontal);
      rt::Scene s = horizontal ? topHalfCovered() : halfCovered(0.5f);
      s.image.spp = spp;
      const float covered = renderScene(s).image.at(0, 0).x / s.materials[1].emission.x;
      // The pixel is k·e·(1/N) for k covered samples: k·fl(1/N) is within an ULP of k/N, and N·that
      // within 1e-6 of the integer k.
      const double k = double(covered) * spp;
      EXPECT_NEAR(k, std::round(k), 1e-5);
      const CoverageCount c = coveredStrata(spp, horizontal);
      EXPECT_GE(std::lround(k), c.sure);
      EXPECT_LE(std::lround(k), c.sure + c.straddling);
      // An even grid puts the edge on a strata line: exact. Row-order strata (sample s in row
      // ⌊s/g⌋) would put both samples of spp 2 in the top half and see 0 for the horizontal edge.
      if (c.straddling == 0) {
        EXPECT_NEAR(covered, float(c.sure) / float(spp), 1e-6f);
      }
    }
  }
  // What the pattern gives, worked by hand: spp 2 is one sample per half either way; spp 3 puts
  // two of three samples in column 0 and one in row 0; spp 5 (g = 3) has 2 sure in column 0.
  EXPECT_EQ(coveredStrata(2, false).sure, 1);
  EXPECT_EQ(coveredStrata(2, true).sure, 1);
  EXPECT_EQ(coveredStrata(3, false).sure, 2);
  EXPECT_EQ(coveredStrata(3, true).sure, 1);
  EXPECT_EQ(coveredStrata(5, false).sure, 2);
  EXPECT_EQ(coveredStrata(5, false).straddling, 2);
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

// --eye-light with adaptive antialiasing: the lattice points a split adds are shaded one at a
// time, the corners in their batch, each k_d·|N·D| (the quad faces the camera, N = +z, |D| = 1).
// Depth 1: the pixel is the mean of its four quarters' corner means, weights (1 2 1; 2 4 2;
// 1 2 1) / 16 over the 3×3 lattice; only the left column (x = 0) sees the quad, whose edge is at
// 0.3 of the pixel.
TEST(Adaptive, EyeLightShadesTheSamplesASplitAdds) {
  rt::Scene s = halfCovered(0.3f);
  s.materials[1].diffuse = Color(0.25f, 0.5f, 1.0f);
  s.image.aa = rt::Antialiasing::Adaptive;
  s.image.aaDepth = 1;
  s.image.aaThreshold = 0.1f;
  const rt::EmbreeIntersector intersector(s);
  rt::RenderOptions options;
  options.shading = rt::CameraShading::EyeLight;
  const rt::RenderResult r = rt::render(s, intersector, options);
  EXPECT_EQ(r.rays.camera, 9u);  // the 4 corners, then the other 5 points of the 3×3 lattice
  EXPECT_EQ(r.rays.shadow, 0u);
  const rt::PinholeCamera camera(s.camera, 1, 1);
  double cosines = 0.0;
  for (int j = 0; j < 3; ++j)
    cosines += (j == 1 ? 2.0 : 1.0) * std::abs(double(camera.ray(0.0, 0.5 * j).direction.z));
  // Float shading (k_d × a float cosine): within 1e-6 of the double sum.
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(r.image.at(0, 0)[c], s.materials[1].diffuse[c] * cosines / 16.0, 1e-6) << c;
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
    EXPECT_EQ(0,
              std::memcmp(one.pixels.data(), two.pixels.data(), one.pixels.size() * sizeof(Color)));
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
