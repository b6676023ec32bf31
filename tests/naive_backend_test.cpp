// The naive O(N·R) backend against Embree, and its test count.
#include <cstring>
#include <filesystem>

#include <gtest/gtest.h>

#include "embree_intersector.h"
#include "image_output.h"
#include "naive_intersector.h"
#include "renderer.h"
#include "scene_loader.h"

namespace fs = std::filesystem;
using rt::Color;

namespace {

rt::Scene load(const fs::path& file, int width, int height) {
  std::vector<std::string> warnings;
  rt::Scene s = rt::loadScene(file, warnings);
  // Small images keep the naive backend quick; 1×1 scenes keep their closed-form pixel.
  if (s.image.width > width) {
    s.image.height = std::max(1, s.image.height * width / s.image.width);
    s.image.width = width;
  }
  (void)height;
  return s;
}

std::vector<fs::path> sceneFiles() {
  std::vector<fs::path> files;
  for (const char* dir : {"/scenes", "/scenes/tests"})
    for (const auto& entry : fs::directory_iterator(std::string(RT_SOURCE_DIR) + dir))
      if (entry.path().extension() == ".json") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

TEST(NaiveBackend, TestsEveryPrimitiveForEveryRay) {
  rt::Scene s = load(std::string(RT_SOURCE_DIR) + "/scenes/whitted.json", 40, 30);
  s.render.maxDepth = 0;
  s.lights.clear();  // camera rays only
  const rt::NaiveIntersector naive(s);
  const rt::RenderResult r = rt::render(s, naive);
  EXPECT_EQ(naive.primitiveCount(), 3u + 1u + 20u);  // spheres, the floor, the icosahedron
  // Counted as the tests are made: a backend that skipped primitives would count fewer.
  EXPECT_EQ(naive.primitiveTests(), r.rays.camera * naive.primitiveCount());
}

TEST(NaiveBackend, ShadowRaysStopAtTheFirstOpaqueBlocker) {
  rt::Scene s = load(std::string(RT_SOURCE_DIR) + "/scenes/whitted.json", 40, 30);
  s.render.maxDepth = 0;
  const rt::NaiveIntersector naive(s);
  const rt::RenderResult r = rt::render(s, naive);
  const uint64_t upper = (r.rays.camera + r.rays.shadow) * naive.primitiveCount();
  // some shadow rays exited early
  EXPECT_LT(naive.primitiveTests(), upper);
  // and shadow rays were tested
  EXPECT_GT(naive.primitiveTests(), r.rays.camera * naive.primitiveCount());
}

// Analytic scenes (no triangles): the naive float backend runs the very routines Embree's user
// geometry runs, so the framebuffers are identical.
TEST(NaiveBackend, AnalyticScenesMatchEmbreeExactly) {
  int compared = 0;
  for (const fs::path& file : sceneFiles()) {
    const rt::Scene s = load(file, 96, 72);
    if (!s.meshes.empty()) continue;
    const rt::EmbreeIntersector embree(s);
    const rt::NaiveIntersector naive(s);
    const rt::Framebuffer a = rt::render(s, embree).image, b = rt::render(s, naive).image;
    EXPECT_EQ(0, std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(Color)))
        << file;
    ++compared;
  }
  EXPECT_GE(compared, 5);
}

TEST(NaiveBackend, TextbookQuadraticsMatchAcrossBackendsToo) {
  const rt::Scene s = load(std::string(RT_SOURCE_DIR) + "/scenes/shapes.json", 96, 72);
  const rt::QuadraticForms textbook{rt::QuadraticForm::Naive, rt::QuadraticForm::Naive};
  const rt::EmbreeIntersector embree(s, {}, textbook), stable(s);
  const rt::NaiveIntersector naive(s, {}, textbook);
  const rt::Framebuffer a = rt::render(s, embree).image, b = rt::render(s, naive).image;
  EXPECT_EQ(0, std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(Color)));
  // The switch reaches the user geometry: the textbook form changes some pixels.
  const rt::Framebuffer c = rt::render(s, stable).image;
  EXPECT_NE(0, std::memcmp(a.pixels.data(), c.pixels.data(), a.pixels.size() * sizeof(Color)));
}

// Mesh scenes: Embree's triangle test and the watertight test may disagree only for camera rays
// through shared edges.
TEST(NaiveBackend, MeshScenesAgreeWithEmbreeBarEdgePixels) {
  int compared = 0;
  for (const fs::path& file : sceneFiles()) {
    const rt::Scene s = load(file, 160, 120);
    if (s.meshes.empty()) continue;
    const rt::EmbreeIntersector embree(s);
    const rt::NaiveIntersector naive(s);
    const rt::Framebuffer a = rt::render(s, embree).image, b = rt::render(s, naive).image;
    std::vector<std::pair<int, int>> differing;
    for (int y = 0; y < a.height; ++y)
      for (int x = 0; x < a.width; ++x)
        for (int c = 0; c < 3; ++c)
          if (std::abs(int(rt::encodeSrgb8(a.at(x, y)[c])) - int(rt::encodeSrgb8(b.at(x, y)[c]))) >
              1) {
            differing.emplace_back(x, y);
            break;
          }
    std::string list;
    for (const auto& [x, y] : differing)
      list += " (" + std::to_string(x) + "," + std::to_string(y) + ")";
    EXPECT_LE(double(differing.size()), 0.001 * double(a.pixels.size())) << file << ":" << list;
    ++compared;
  }
  EXPECT_GE(compared, 2);
}

TEST(NaiveBackend, EveryTriangleTestAndDoublePrecisionRenderTheMeshScene) {
  rt::Scene s = load(std::string(RT_SOURCE_DIR) + "/scenes/tests/mesh.json", 64, 48);
  const rt::EmbreeIntersector embree(s);
  const rt::Framebuffer reference = rt::render(s, embree).image;
  for (auto test : {rt::TriangleTest::InsideOutside, rt::TriangleTest::Barycentric,
                    rt::TriangleTest::Projection, rt::TriangleTest::MollerTrumbore,
                    rt::TriangleTest::MollerTrumboreEps, rt::TriangleTest::Watertight})
    for (auto precision : {rt::Precision::Float, rt::Precision::Double}) {
      const rt::NaiveIntersector naive(s, rt::NaiveOptions{test, precision});
      const rt::Framebuffer image = rt::render(s, naive).image;
      int differing = 0;
      for (size_t i = 0; i < image.pixels.size(); ++i)
        differing += glm::length(image.pixels[i] - reference.pixels[i]) > 2.0f / 255.0f;
      // 3072 pixels, a 20-face icosahedron: its edges cross a few dozen pixel centres at most.
      EXPECT_LE(differing, 30) << rt::triangleTestName(test)
                               << (precision == rt::Precision::Double ? " double" : " float");
    }
}
