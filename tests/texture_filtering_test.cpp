// Footprint filtering against closed forms: mip levels as means of their parents, the level a
// footprint picks, the box-filtered checker, and ray differentials from the camera, on a plane
// and after a mirror, against finite differences of neighbouring rays.
#include <cmath>
#include <random>

#include <glm/geometric.hpp>

#include <gtest/gtest.h>

#include "camera.h"
#include "embree_intersector.h"
#include "mip_pyramid.h"
#include "ray_differential.h"
#include "renderer.h"
#include "scene_builder.h"
#include "surface_interaction.h"
#include "surface_material.h"
#include "texture_sampling.h"

using glm::vec2;
using glm::vec3;
using glm::vec4;

namespace {

rt::TextureImage randomImage(int width, int height, unsigned seed) {
  rt::TextureImage image;
  image.width = width;
  image.height = height;
  image.texels.resize(size_t(width) * size_t(height));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (vec4& t : image.texels) t = vec4(u(rng), u(rng), u(rng), u(rng));
  return image;
}

// Pixel-sized texels of alternating black and white: every 2 × 2 block averages to grey.
rt::TextureImage checkerImage(int size) {
  rt::TextureImage image;
  image.width = image.height = size;
  image.texels.resize(size_t(size) * size_t(size));
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x)
      image.texels[size_t(y * size + x)] = vec4(vec3(float((x + y) % 2)), 1.0f);
  rt::buildMipPyramid(image);
  return image;
}

TEST(MipPyramid, EveryTexelIsTheMeanOfItsParents) {
  for (const auto [w, h] : {std::pair{8, 8}, {7, 5}, {1, 6}, {13, 1}, {2, 3}}) {
    SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h));
    rt::TextureImage image = randomImage(w, h, unsigned(w * 31 + h));
    rt::buildMipPyramid(image);
    ASSERT_EQ(image.levelCount(), 1 + int(std::floor(std::log2(double(std::max(w, h))))));
    for (int level = 1; level < image.levelCount(); ++level) {
      const rt::LevelView above = rt::mipLevel(image, level - 1), here = rt::mipLevel(image, level);
      ASSERT_EQ(here.width, std::max(1, above.width / 2));
      ASSERT_EQ(here.height, std::max(1, above.height / 2));
      // Parents by the rule, computed here independently: each parent texel goes to child
      // min(i / 2, child − 1), so every parent counts once.
      std::vector<glm::dvec4> sum(size_t(here.width * here.height), glm::dvec4(0.0));
      std::vector<int> count(sum.size(), 0);
      for (int y = 0; y < above.height; ++y)
        for (int x = 0; x < above.width; ++x) {
          const int cx = std::min(x / 2, here.width - 1), cy = std::min(y / 2, here.height - 1);
          sum[size_t(cy * here.width + cx)] += glm::dvec4(above.texels[y * above.width + x]);
          ++count[size_t(cy * here.width + cx)];
        }
      for (size_t i = 0; i < sum.size(); ++i)
        for (int c = 0; c < 4; ++c)
          EXPECT_NEAR(here.texels[i][c], sum[i][c] / count[i], 1e-6) << "level " << level;
    }
    EXPECT_EQ(rt::mipLevel(image, image.levelCount() - 1).width, 1);
    EXPECT_EQ(rt::mipLevel(image, image.levelCount() - 1).height, 1);
  }
}

TEST(MipPyramid, TheTopLevelIsTheImagesMeanForPowersOfTwo) {
  rt::TextureImage image = randomImage(16, 4, 7);
  rt::buildMipPyramid(image);
  glm::dvec4 mean(0.0);
  for (const vec4& t : image.texels) mean += glm::dvec4(t) / double(image.texels.size());
  const rt::LevelView top = rt::mipLevel(image, image.levelCount() - 1);
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(top.texels[0][c], mean[c], 1e-6);
}

TEST(FootprintLevel, AFootprintOfTwoToTheKTexelsPicksLevelK) {
  rt::TextureImage image = checkerImage(64);
  rt::TextureRef ref;
  ref.image = 0;
  for (int k = 0; k <= 6; ++k) {
    const float texels = std::ldexp(1.0f, k);
    const rt::UvFootprint f{vec2(texels / 64.0f, 0.0f), vec2(0.0f, texels / 128.0f)};
    EXPECT_FLOAT_EQ(rt::mipLevelOf(image, ref, f), float(k));
  }
  // The texture transform's scale multiplies the footprint: ×4 in u is two levels up.
  ref.uvTransform[0][0] = 4.0f;
  EXPECT_FLOAT_EQ(rt::mipLevelOf(image, ref, {vec2(1.0f / 64.0f, 0.0f), vec2(0.0f)}), 2.0f);
  ref.uvTransform = glm::mat3(1.0f);
  EXPECT_TRUE(std::isinf(rt::mipLevelOf(image, ref, {})));  // a point: magnified without bound
}

TEST(FootprintLevel, TrilinearReadsTheLevelsItBlends) {
  const rt::TextureImage image = checkerImage(64);
  rt::TextureRef ref;
  ref.image = 0;
  const vec2 uv(0.3f, 0.7f);
  // Level 1 and above are all 0.5 grey; level 0 alternates.
  // Round footprints (two equal, perpendicular vectors): one lookup.
  const auto round = [](float texels) {
    return rt::UvFootprint{vec2(texels / 64, 0.0f), vec2(0.0f, texels / 64)};
  };
  const rt::UvFootprint two = round(2.0f);
  EXPECT_FLOAT_EQ(rt::sampleTexture(image, ref, uv, two, false).r, 0.5f);
  const rt::UvFootprint one = round(1.0f);  // λ = 0: level 0, bilinear
  EXPECT_EQ(rt::sampleTexture(image, ref, uv, one, false), rt::sampleTexture(image, ref, uv));
  const rt::UvFootprint between = round(std::sqrt(2.0f));  // λ = 0.5
  const float level0 = rt::sampleTexture(image, ref, uv).r;
  EXPECT_NEAR(rt::sampleTexture(image, ref, uv, between, false).r, 0.5f * level0 + 0.25f, 1e-6);
  // No mipmaps asked for: level 0 whatever the footprint, unless mipmaps are forced.
  ref.mipFilter = rt::MipFilter::None;
  EXPECT_EQ(rt::sampleTexture(image, ref, uv, two, false), rt::sampleTexture(image, ref, uv));
  EXPECT_FLOAT_EQ(rt::sampleTexture(image, ref, uv, two, true).r, 0.5f);
}

TEST(FootprintLevel, AnElongatedFootprintKeepsItsShortAxisSharp) {
  // Rows alternating black and white, one texel high; a footprint 8 texels along u and 1 along v.
  rt::TextureImage image;
  image.width = image.height = 64;
  image.texels.resize(64 * 64);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) image.texels[size_t(y * 64 + x)] = vec4(vec3(float(y % 2)), 1.0f);
  rt::buildMipPyramid(image);
  rt::TextureRef ref;
  ref.image = 0;
  const float n = float(rt::kMaxProbes);
  const rt::UvFootprint longInU{vec2(n / 64, 0.0f), vec2(0.0f, 1.0f / 64)};
  // kMaxProbes level-0 lookups along the row at v = row 5's centre: all white.
  EXPECT_FLOAT_EQ(rt::sampleTexture(image, ref, vec2(0.37f, 5.5f / 64), longInU, false).r, 1.0f);
  EXPECT_FLOAT_EQ(rt::sampleTexture(image, ref, vec2(0.37f, 6.5f / 64), longInU, false).r, 0.0f);
  // A round footprint of the long axis's length blurs the rows to grey (level log2 kMaxProbes).
  const rt::UvFootprint round{vec2(n / 64, 0.0f), vec2(0.0f, n / 64)};
  EXPECT_FLOAT_EQ(rt::sampleTexture(image, ref, vec2(0.37f, 5.5f / 64), round, false).r, 0.5f);
  // Past kMaxProbes the level rises: 64 texels long takes kMaxProbes lookups, each blurred.
  const rt::UvFootprint veryLong{vec2(1.0f, 0.0f), vec2(0.0f, 1.0f / 64)};
  EXPECT_FLOAT_EQ(rt::sampleTexture(image, ref, vec2(0.37f, 5.5f / 64), veryLong, false).r, 0.5f);
}

TEST(FootprintLevel, MagnifiedNearestStaysNearest) {
  const rt::TextureImage image = checkerImage(4);
  rt::TextureRef ref;
  ref.image = 0;
  ref.magFilter = rt::TexelFilter::Nearest;
  const rt::UvFootprint small{vec2(0.01f / 4, 0.0f), vec2(0.0f)};
  // Texel (1, 0) covers u in [0.25, 0.5): white; its left edge blends under LINEAR.
  EXPECT_EQ(rt::sampleTexture(image, ref, vec2(0.26f, 0.1f), small, false).r, 1.0f);
  EXPECT_EQ(rt::sampleTexture(image, ref, vec2(0.24f, 0.1f), small, false).r, 0.0f);
  ref.magFilter = rt::TexelFilter::Linear;
  EXPECT_NEAR(rt::sampleTexture(image, ref, vec2(0.25f, 0.125f), small, false).r, 0.5f, 1e-6);
}

// The odd cells' share of a box, against a midpoint sum over the box.
double oddShareBySum(double x, double w) {
  const int n = 200000;
  double odd = 0.0;
  for (int i = 0; i < n; ++i) {
    const double u = x - 0.5 * w + (i + 0.5) * w / n;
    odd += std::fmod(std::floor(u), 2.0) != 0.0 ? 1.0 : 0.0;
  }
  return odd / n;
}

TEST(FilteredChecker, OddCellShareIsTheBoxFilteredParity) {
  EXPECT_EQ(rt::oddCellShare(0.5, 0.0), 0.0);  // a point: its cell
  EXPECT_EQ(rt::oddCellShare(1.5, 0.0), 1.0);
  EXPECT_EQ(rt::oddCellShare(-0.5, 0.0), 1.0);  // floor(−0.5) = −1 is odd
  EXPECT_DOUBLE_EQ(rt::oddCellShare(0.25, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(rt::oddCellShare(1.0, 1.0), 0.5);
  EXPECT_DOUBLE_EQ(rt::oddCellShare(3.7, 2.0), 0.5);  // a whole period
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> pos(-50.0, 50.0), width(0.0, 5.0);
  for (int i = 0; i < 50; ++i) {
    const double x = pos(rng), w = width(rng);
    EXPECT_NEAR(rt::oddCellShare(x, w), oddShareBySum(x, w), 1e-4) << x << " " << w;
  }
  // Far from the origin the share is computed from x within its period: nothing lost.
  EXPECT_NEAR(rt::oddCellShare(1e9 + 1.25, 0.5), 1.0, 1e-12);
}

rt::Scene planeScene(int size, float fovY, float distance) {
  rt::test::SceneBuilder b(size, size);
  rt::Material m;
  m.checker = rt::Checker{rt::Color(0.0f), 1.0f};
  b.material("checker", m);
  b.plane(vec3(0.0f), vec3(0, 1, 0), "checker");
  b.camera().from = vec3(0.0f, distance, 0.0f);
  b.camera().to = vec3(0.0f);
  b.camera().up = vec3(0, 0, -1);
  b.camera().fovY = fovY;
  return b.build();
}

TEST(RayDifferentials, CameraDifferentialsAreTheNeighbouringRaysDifference) {
  rt::Camera camera;
  camera.from = vec3(1, 2, 3);
  camera.to = vec3(0.5f, 0.0f, -1.0f);
  camera.fovY = 60.0f;
  const rt::PinholeCamera pinhole(camera, 320, 240);
  for (const auto [x, y] : {std::pair{10.5, 20.5}, {160.0, 120.0}, {300.5, 230.5}}) {
    const rt::Ray r = pinhole.ray(x, y);
    const rt::RayDifferential d = pinhole.differential(r, 1.0);
    // Central differences over half a pixel: truncation O(h²) (about 1e-5 of the derivative
    // here), float directions' rounding 6e-8 / (2h) = 6e-8.
    const double h = 0.5;
    const vec3 ddx =
        (glm::vec3(pinhole.ray(x + h, y).direction) - pinhole.ray(x - h, y).direction) /
        float(2 * h);
    const vec3 ddy =
        (glm::vec3(pinhole.ray(x, y + h).direction) - pinhole.ray(x, y - h).direction) /
        float(2 * h);
    EXPECT_LT(glm::length(d.dddx - ddx), 1e-3f * glm::length(ddx));
    EXPECT_LT(glm::length(d.dddy - ddy), 1e-3f * glm::length(ddy));
    EXPECT_EQ(d.dodx, vec3(0.0f));
  }
}

TEST(RayDifferentials, AHeadOnPlanesFootprintIsThePixelsSize) {
  // Looking straight down from height D with vertical field of view θ over N pixels, one pixel
  // step at the image's centre moves the hit by 2 D tan(θ/2) / N.
  const float distance = 10.0f, fov = 40.0f;
  const int size = 64;
  const rt::Scene scene = planeScene(size, fov, distance);
  const rt::PinholeCamera pinhole(scene.camera, size, size);
  const rt::Ray ray = pinhole.ray(32.0, 32.0);
  const rt::EmbreeIntersector intersector(scene);
  rt::Hit hit;
  intersector.intersect(ray, hit);
  ASSERT_TRUE(hit.found());
  const rt::SurfaceInteraction si = rt::surfaceInteraction(scene, ray, hit);
  const rt::SurfaceDifferentials f = rt::surfaceDifferentials(
      scene, hit, si, ray.origin, glm::normalize(ray.direction), pinhole.differential(ray, 1.0));
  const double expected = 2.0 * distance * std::tan(fov * M_PI / 360.0) / size;
  EXPECT_NEAR(glm::length(f.dpdx), expected, 1e-5 * expected);
  EXPECT_NEAR(glm::length(f.dpdy), expected, 1e-5 * expected);
  EXPECT_NEAR(glm::dot(f.dpdx, f.dpdy), 0.0, 1e-6 * expected * expected);
  EXPECT_NEAR(f.dpdx.y, 0.0f, 1e-7);  // on the plane
  // The plane's pattern coordinates move as far.
  EXPECT_NEAR(glm::length(f.dpatterndx), expected, 1e-5 * expected);
}

TEST(RayDifferentials, AMirrorSpheresReflectionMatchesNeighbouringRays) {
  // The reflected direction's change per pixel, from the sphere's curvature, against the reflected
  // directions of the neighbouring camera rays.
  rt::test::SceneBuilder b(200, 200);
  b.sphere(vec3(0.0f), 1.0f);
  b.camera().from = vec3(0, 0, 6);
  b.camera().fovY = 30.0f;
  const rt::Scene scene = b.build();
  const rt::PinholeCamera pinhole(scene.camera, 200, 200);
  const rt::EmbreeIntersector intersector(scene);
  const auto reflected = [&](double x, double y, rt::SurfaceInteraction& si, rt::Hit& hit) {
    const rt::Ray ray = pinhole.ray(x, y);
    hit = rt::Hit{};
    intersector.intersect(ray, hit);
    si = rt::surfaceInteraction(scene, ray, hit);
    const glm::dvec3 d = glm::normalize(glm::dvec3(ray.direction));
    return d - 2.0 * glm::dot(d, si.nsExact) * si.nsExact;
  };
  for (const auto [x, y] : {std::pair{100.0, 100.0}, {120.5, 90.5}, {70.5, 130.5}}) {
    rt::SurfaceInteraction si;
    rt::Hit hit;
    reflected(x, y, si, hit);
    ASSERT_TRUE(hit.found());
    const rt::Ray ray = pinhole.ray(x, y);
    const rt::RayDifferential camera = pinhole.differential(ray, 1.0);
    const vec3 d = glm::normalize(ray.direction);
    const rt::SurfaceDifferentials f =
        rt::surfaceDifferentials(scene, hit, si, ray.origin, d, camera);
    const rt::RayDifferential r = rt::reflectedDifferential(d, si.ns, f.dndx, f.dndy, f, camera);
    rt::SurfaceInteraction s1, s2;
    rt::Hit h1, h2;
    const double step = 0.05;
    const glm::dvec3 fd =
        (reflected(x + step, y, s1, h1) - reflected(x - step, y, s2, h2)) / (2 * step);
    EXPECT_LT(glm::length(glm::dvec3(r.dddx) - fd), 0.02 * glm::length(fd)) << x << "," << y;
    // The sphere spreads a pixel's rays far wider than the camera does.
    EXPECT_GT(glm::length(r.dddx), 3.0f * glm::length(camera.dddx));
  }
}

TEST(FilteredChecker, AHeadOnPlaneIsTheBoxFilteredCheckerAtEveryPixel) {
  // Cells 1 unit wide seen at 0.85 units per pixel: each pixel's value is the share of odd cells
  // under its box (the checker colour black, diffuse 0.8, lit by an ambient 1 only).
  const rt::Scene base = planeScene(48, 60.0f, 35.0f);
  rt::Scene scene = base;
  scene.render.ambient = rt::Color(1.0f);
  const rt::EmbreeIntersector intersector(scene);
  const rt::Framebuffer image = rt::render(scene, intersector).image;
  const rt::PinholeCamera pinhole(scene.camera, 48, 48);
  double worst = 0.0;
  for (int y = 0; y < 48; y += 5)
    for (int x = 0; x < 48; x += 3) {
      const rt::Ray ray = pinhole.ray(x + 0.5, y + 0.5);
      rt::Hit hit;
      intersector.intersect(ray, hit);
      const rt::SurfaceInteraction si = rt::surfaceInteraction(scene, ray, hit);
      const rt::SurfaceDifferentials f =
          rt::surfaceDifferentials(scene, hit, si, ray.origin, glm::normalize(ray.direction),
                                   pinhole.differential(ray, 1.0));
      // pixel box over both axes of the plane, separable: sign means multiply
      double sign = 1.0;
      for (int a = 0; a < 2; ++a)
        sign *=
            1.0 - 2.0 * oddShareBySum(si.pattern[a], std::hypot(f.dpatterndx[a], f.dpatterndy[a]));
      const double expected = 0.8 * (1.0 - 0.5 * (1.0 - sign));
      worst = std::max(worst, std::abs(double(image.at(x, y).x) - expected));
    }
  EXPECT_LT(worst, 2e-4);  // the sum's error at 2·10^5 steps, 1e-5, plus float shading
  // And it differs from the point-sampled checker somewhere: the filter does something.
  scene.render.textureFilter = rt::TextureFiltering::Off;
  const rt::Framebuffer point = rt::render(scene, rt::EmbreeIntersector(scene)).image;
  int differing = 0;
  for (size_t i = 0; i < image.pixels.size(); ++i) differing += image.pixels[i] != point.pixels[i];
  EXPECT_GT(differing, 100);
  for (const rt::Color& c : point.pixels) EXPECT_TRUE(c.x == 0.0f || c.x == 0.8f);
}

}  // namespace
