// glTF loading: the third-party sample files (triangle counts, renders), then small files built
// here for primitive modes, sparse and quantized accessors, transforms and bad input.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "camera.h"
#include "embree_intersector.h"
#include "gltf_builder.h"
#include "gltf_loader.h"
#include "image_output.h"
#include "input_error.h"
#include "naive_intersector.h"
#include "renderer.h"
#include "scene_loader.h"
#include "spawn_ray.h"
#include "surface_material.h"

namespace fs = std::filesystem;
using Json = nlohmann::json;
using namespace rt;
using namespace rt::test;

namespace {

const fs::path kSamples = fs::path(RT_SOURCE_DIR "/../shared/scenes-ext");

#define EXPECT_CONTAINS(haystack, needle)                          \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) \
      << "expected to find: " << (needle) << "\n                in: " << (haystack)

// The manifest's files with a count (null entries are not comparable, per its notes).
std::vector<std::pair<std::string, size_t>> manifest() {
  std::ifstream in(kSamples / "MANIFEST.json");
  const Json j = Json::parse(in);
  std::vector<std::pair<std::string, size_t>> out;
  for (const auto& [file, count] : j.at("triangles").items())
    if (!count.is_null()) out.emplace_back(file, count.get<size_t>());
  return out;
}

// Sums the counts in removeInvalidTriangles' warnings: mesh "<name>": dropped N ...
size_t droppedTriangles(const std::vector<std::string>& warnings) {
  size_t total = 0;
  for (const std::string& w : warnings) {
    const size_t at = w.find("\": dropped ");
    if (w.rfind("mesh \"", 0) == 0 && at != std::string::npos)
      total += std::stoul(w.substr(at + 11));
  }
  return total;
}

struct RenderCheck {
  bool finite = true;
  size_t differing = 0;  // pixels not equal to the background
  bool constant = true;
};

RenderCheck renderSmall(Scene scene) {
  scene.image.width = 64;
  scene.image.height = 48;
  const EmbreeIntersector intersector(scene);
  const RenderResult result = render(scene, intersector);
  RenderCheck check;
  for (const Color& p : result.image.pixels) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) check.finite = false;
    if (p != scene.render.background) ++check.differing;
    if (p != result.image.pixels.front()) check.constant = false;
  }
  return check;
}

TEST(GltfSamples, TriangleCountsMatchTheManifest) {
  if (!fs::exists(kSamples / "MANIFEST.json"))
    GTEST_SKIP() << "no sample scenes at " << kSamples
                 << " (the shared scenes-ext directory is absent)";
  const auto files = manifest();
  ASSERT_FALSE(files.empty());
  for (const auto& [file, expected] : files) {
    SCOPED_TRACE(file);
    std::vector<std::string> warnings;
    Scene scene;
    ASSERT_NO_THROW(scene = loadGltf(kSamples / file, warnings)) << file;
    // The manifest counts every triangle, degenerate or not: add back those the loader dropped.
    EXPECT_EQ(scene.triangleCount() + droppedTriangles(warnings), expected) << file;
  }
}

TEST(GltfSamples, RenderFiniteAndNotBlank) {
  if (!fs::exists(kSamples / "MANIFEST.json"))
    GTEST_SKIP() << "no sample scenes at " << kSamples
                 << " (the shared scenes-ext directory is absent)";
  for (const auto& [file, expected] : manifest()) {
    SCOPED_TRACE(file);
    std::vector<std::string> warnings;
    const RenderCheck check = renderSmall(loadGltf(kSamples / file, warnings));
    EXPECT_TRUE(check.finite) << file;
    EXPECT_FALSE(check.constant) << file;
    EXPECT_GT(check.differing, 0u) << file;
  }
}

// Every sample, Embree against the naive backend (float, watertight) at 64×48: the images may
// differ only where a camera ray passes a shared edge, the bound the naive backend's mesh scenes
// meet (at most 0.1% of pixels more than one 8-bit step apart), or 3 pixels at this size, and
// where Embree's shadow ray re-hits the triangle it leaves (bounded apart, below). Samples
// over 110k triangles are compared on the busiest window of the image (8×4 pixels past 500k
// triangles, else 16×16) at depth 1, so that the naive backend takes a second or two, not
// minutes; a crop renders the very pixels of the full image. One test per file, so ctest runs
// them in parallel.
class GltfSampleBackends : public ::testing::TestWithParam<std::string> {};

namespace {

// The window of w × h pixels (at multiples of 4, the packet blocks) holding the most pixels that
// are not the background: where the comparison has something to compare.
PixelWindow busiestWindow(const Framebuffer& image, const Color& background, int w, int h) {
  PixelWindow best{0, 0, w, h};
  int bestCount = -1;
  for (int y0 = 0; y0 + h <= image.height; y0 += 4)
    for (int x0 = 0; x0 + w <= image.width; x0 += 4) {
      int count = 0;
      for (int y = y0; y < y0 + h; ++y)
        for (int x = x0; x < x0 + w; ++x) count += image.at(x, y) != background;
      if (count > bestCount) bestCount = count, best = PixelWindow{x0, y0, x0 + w, y0 + h};
    }
  return best;
}

// Whether a shadow ray from Embree's hit `hit` of `ray` hits, in Embree, the very triangle it
// leaves. The ray starts off the triangle's plane on the side it travels to, so it cannot meet
// that plane again: such a hit is Embree's float rounding, not geometry. The error-bound offset
// (float_error.h) covers the error of the hit point, not that of Embree's test, which first
// subtracts the ray origin from the vertices: on a triangle tilted a little off an axis, that
// subtraction's rounding (an ULP of the vertex coordinates, times the normal's small component)
// can exceed the offset (NormalTangentMirrorTest's tiles are tilted by 7.5e-8 rad: offsets of
// 9e-16, self-hits at t ~ 3e-17). Both traversals do it, on different pixels as their hits differ
// by an ULP; the naive reference's watertight test bounds its own error and does not.
bool shadowReHitsItsTriangle(const Scene& scene, const EmbreeIntersector& embree, const Ray& ray,
                             const Hit& hit) {
  if (!hit.found() || hit.kind != ShapeKind::Triangle) return false;
  const SurfaceInteraction si = surfaceInteraction(scene, ray, hit);
  for (const Light& light : scene.lights) {
    const auto* spot = std::get_if<SpotLight>(&light);
    const PointLight* point = spot ? &spot->point : std::get_if<PointLight>(&light);
    const auto* directional = std::get_if<DirectionalLight>(&light);
    Ray shadow;
    if (point) {
      if (point->position == si.p) continue;
      shadow =
          spawnRayTo(si, glm::normalize(point->position - si.p), point->position, scene.render);
    } else {
      shadow = spawnRay(si, -directional->direction, scene.render);
    }
    Hit again;
    if (embree.intersect(shadow, again) && again.kind == ShapeKind::Triangle &&
        again.shape == hit.shape && again.instance == hit.instance && again.prim == hit.prim)
      return true;
  }
  return false;
}

}  // namespace

TEST_P(GltfSampleBackends, EmbreeMatchesTheNaiveReference) {
  const fs::path file = fs::path(RT_SOURCE_DIR) / GetParam();
  if (!fs::exists(file))
    GTEST_SKIP() << "no sample scene " << file << " (the shared scenes-ext directory is absent)";
  std::vector<std::string> warnings;
  Scene scene = loadGltf(file, warnings, {.files = {.allowOutsidePaths = true}});
  scene.image.width = 64;
  scene.image.height = 48;
  const size_t triangles = scene.triangleCount();
  // Past 110k triangles a naive ray costs milliseconds: mirror chains are cut at depth 1 (for both
  // backends; each deeper ray would be one more of the same comparison).
  if (triangles > 110000) scene.render.maxDepth = std::min(scene.render.maxDepth, 1);
  const EmbreeIntersector embree(scene);
  const NaiveIntersector naive(scene);
  const Framebuffer a = render(scene, embree).image;
  PixelWindow window{0, 0, a.width, a.height};
  RenderOptions naiveOptions;
  if (triangles > 110000) {
    window = triangles > 500000 ? busiestWindow(a, scene.render.background, 8, 4)
                                : busiestWindow(a, scene.render.background, 16, 16);
    naiveOptions.crop = window;
    int covered = 0;
    for (int y = window.y0; y < window.y1; ++y)
      for (int x = window.x0; x < window.x1; ++x) covered += a.at(x, y) != scene.render.background;
    EXPECT_GT(covered, (window.x1 - window.x0) * (window.y1 - window.y0) / 2)
        << "the window shows the model";
  }
  const Framebuffer b = render(scene, naive, naiveOptions).image;
  // A pixel whose centre ray both backends hit at the same t, on different surfaces, is a tie (a
  // ray through the corner line of two meshes, as in the Cornell boxes): listed, not counted.
  const PinholeCamera camera(scene.camera, scene.image.width, scene.image.height);
  int differing = 0, selfShadowed = 0;
  std::string ties, selfShadowedAt;
  for (int y = window.y0; y < window.y1; ++y)
    for (int x = window.x0; x < window.x1; ++x) {
      bool differs = false;
      for (int c = 0; c < 3; ++c)
        differs |= std::abs(int(encodeSrgb8(a.at(x, y)[c])) - int(encodeSrgb8(b.at(x, y)[c]))) > 1;
      if (!differs) continue;
      // The hit the render used: camera rays go to Embree as one packet per 4×4 pixel block (the
      // image is a multiple of 4 wide and high, so every block is whole), and on a tie the packet
      // kernel may pick another surface than the single-ray one.
      std::array<Ray, 16> block;
      std::array<Hit, 16> blockHits;
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i)
          block[size_t(4 * j + i)] = camera.ray(x / 4 * 4 + i + 0.5, y / 4 * 4 + j + 0.5);
      embree.intersectCoherent(block, blockHits);
      const Ray ray = camera.ray(x + 0.5, y + 0.5);
      const Hit he = blockHits[size_t(4 * (y % 4) + x % 4)];
      Hit hn;
      naive.intersect(ray, hn);
      const bool tie = he.found() && hn.found() && std::abs(he.t - hn.t) <= 1e-5f * he.t &&
                       (he.shape != hn.shape || he.instance != hn.instance);
      const std::string at = " (" + std::to_string(x) + "," + std::to_string(y) + ")";
      if (tie)
        ties += at;
      else if (shadowReHitsItsTriangle(scene, embree, ray, he))
        ++selfShadowed, selfShadowedAt += at;
      else
        ++differing;
    }
  EXPECT_LE(differing, 3) << GetParam() << "; ties:" << ties
                          << "; self-shadowed:" << selfShadowedAt;
  // Pixels Embree darkens by a shadow ray re-hitting the triangle it leaves (see
  // shadowReHitsItsTriangle) are listed and bounded apart. Measured: only NormalTangentMirrorTest
  // has any, 4 in robust traversal and 1 with fast, all lit in the naive reference (float and
  // double); the bound is twice that, 0.25% of the pixels.
  EXPECT_LE(selfShadowed, 8) << GetParam() << ":" << selfShadowedAt;
  if (selfShadowed > 0)
    std::printf("%s: %d pixels self-shadowed in Embree:%s\n", GetParam().c_str(), selfShadowed,
                selfShadowedAt.c_str());
}

std::vector<std::string> sampleFiles() {
  std::vector<std::string> files;
  std::ifstream in(kSamples / "MANIFEST.json");
  if (!in) return {"../shared/scenes-ext/(none)"};
  const Json manifest = Json::parse(in);  // a named object: items() of a temporary would dangle
  for (const auto& [file, count] : manifest.at("triangles").items())
    files.push_back("../shared/scenes-ext/" + file);
  return files;
}

// The models in the repository (scenes/models/), with their triangle counts as counted
// independently (trimesh 5.2.4, as ../shared/scenes-ext/MANIFEST.json counts the same files).
const std::vector<std::pair<std::string, size_t>> kRepositoryModels = {
    {"scenes/models/cornell-box/CornellBox-Original.glb", 36},
    {"scenes/models/spot/spot.glb", 5856},
    {"scenes/models/box-textured/BoxTextured.glb", 12},
    {"scenes/models/duck/Duck.glb", 4212},
};

std::vector<std::string> repositoryModelFiles() {
  std::vector<std::string> files;
  for (const auto& [file, count] : kRepositoryModels) files.push_back(file);
  return files;
}

TEST(RepositoryModels, LoadWithTheirTriangleCountsAndRender) {
  for (const auto& [file, expected] : kRepositoryModels) {
    SCOPED_TRACE(file);
    std::vector<std::string> warnings;
    Scene scene;
    ASSERT_NO_THROW(scene = loadGltf(fs::path(RT_SOURCE_DIR) / file, warnings));
    EXPECT_EQ(scene.triangleCount() + droppedTriangles(warnings), expected);
    const RenderCheck check = renderSmall(scene);
    EXPECT_TRUE(check.finite);
    EXPECT_FALSE(check.constant);
    EXPECT_GT(check.differing, 64u * 48u / 50) << "the model is in view, not a speck";
  }
}

TEST(RepositoryModels, TexturedModelsCarryTheirTextures) {
  for (const char* file :
       {"scenes/models/spot/spot.glb", "scenes/models/box-textured/BoxTextured.glb",
        "scenes/models/duck/Duck.glb"}) {
    SCOPED_TRACE(file);
    std::vector<std::string> warnings;
    const Scene scene = loadGltf(fs::path(RT_SOURCE_DIR) / file, warnings);
    ASSERT_EQ(scene.images.size(), 1u);
    EXPECT_GE(scene.images[0].width, 256);
    EXPECT_GE(scene.images[0].height, 256);
  }
}

std::string sampleName(const ::testing::TestParamInfo<std::string>& info) {
  std::string name = fs::path(info.param).stem().string() + "_" + std::to_string(info.index);
  for (char& ch : name)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return name;
}

INSTANTIATE_TEST_SUITE_P(Samples, GltfSampleBackends, ::testing::ValuesIn(sampleFiles()),
                         sampleName);
INSTANTIATE_TEST_SUITE_P(RepositoryModels, GltfSampleBackends,
                         ::testing::ValuesIn(repositoryModelFiles()), sampleName);

// ---- small files built here ----

glm::vec3 faceNormal(const TriangleMesh& m, const glm::uvec3& t) {
  return glm::normalize(
      glm::cross(m.positions[t.y] - m.positions[t.x], m.positions[t.z] - m.positions[t.x]));
}

// Five vertices zig-zagging along +x in the z = 0 plane.
const std::vector<float> kZigZag = {0, 0, 0, 0, 1, 0, 1, 0, 0, 1, 1, 0, 2, 0, 0};

TEST(GltfLoader, TriangleStripAlternatesToOneWinding) {
  Builder b;
  b.single({{"attributes", {{"POSITION", b.positions(kZigZag)}}}, {"mode", 5}});
  const Scene s = load(b, "strip");
  ASSERT_EQ(s.meshes.size(), 1u);
  const auto& t = s.meshes[0].triangles;
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[0], glm::uvec3(0, 1, 2));
  EXPECT_EQ(t[1], glm::uvec3(1, 3, 2));
  EXPECT_EQ(t[2], glm::uvec3(2, 3, 4));
  for (const auto& tri : t) EXPECT_FLOAT_EQ(faceNormal(s.meshes[0], tri).z, -1.0f);
}

TEST(GltfLoader, TriangleFanAroundTheFirstVertex) {
  Builder b;
  // A unit square's corners counter-clockwise seen from +z, then the centre of the top edge.
  b.single({{"attributes",
             {{"POSITION", b.positions({0, 0, 0, 1, 0, 0, 1, 1, 0, 0.5f, 1.5f, 0, 0, 1, 0})}}},
            {"mode", 6}});
  const Scene s = load(b, "fan");
  ASSERT_EQ(s.meshes.size(), 1u);
  const auto& t = s.meshes[0].triangles;
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[0], glm::uvec3(1, 2, 0));
  EXPECT_EQ(t[1], glm::uvec3(2, 3, 0));
  EXPECT_EQ(t[2], glm::uvec3(3, 4, 0));
  for (const auto& tri : t) EXPECT_FLOAT_EQ(faceNormal(s.meshes[0], tri).z, 1.0f);
}

TEST(GltfLoader, SparseAccessorOverridesTheListedPositions) {
  Builder b;
  const int base = b.view(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 5, 5});
  const int idx = b.view(std::vector<uint16_t>{1, 3});
  const int val = b.view(std::vector<float>{2, 0, 0, 0, 0, 7});
  const int a = b.accessor(base, kFloat, "VEC3", 4);
  b.doc["accessors"][size_t(a)]["sparse"] = {
      {"count", 2},
      {"indices", {{"bufferView", idx}, {"componentType", kUShort}}},
      {"values", {{"bufferView", val}}}};
  const int ind = b.accessor(b.view(std::vector<uint8_t>{0, 1, 2, 0, 2, 3}), kUByte, "SCALAR", 6);
  b.single({{"attributes", {{"POSITION", a}}}, {"indices", ind}});
  const Scene s = load(b, "sparse");
  ASSERT_EQ(s.meshes.size(), 1u);
  const auto& p = s.meshes[0].positions;
  ASSERT_EQ(p.size(), 4u);
  EXPECT_EQ(p[0], glm::vec3(0, 0, 0));
  EXPECT_EQ(p[1], glm::vec3(2, 0, 0));
  EXPECT_EQ(p[2], glm::vec3(0, 1, 0));
  EXPECT_EQ(p[3], glm::vec3(0, 0, 7));
}

TEST(GltfLoader, NormalizedUShortPositionsDecodePerSpec) {
  Builder b;
  b.doc["extensionsUsed"] = {"KHR_mesh_quantization"};
  b.doc["extensionsRequired"] = {"KHR_mesh_quantization"};
  // Padded to 8 bytes per vertex (byteStride 8), as attributes must be 4-byte aligned.
  const int v = b.view(std::vector<uint16_t>{0, 0, 0, 0, 65535, 0, 0, 0, 0, 32768, 13107, 0}, 8);
  const int a = b.accessor(v, kUShort, "VEC3", 3, true);
  b.single({{"attributes", {{"POSITION", a}}}});
  const Scene s = load(b, "quantized");
  ASSERT_EQ(s.meshes.size(), 1u);
  const auto& p = s.meshes[0].positions;
  EXPECT_EQ(p[1], glm::vec3(1, 0, 0));
  EXPECT_EQ(p[2], glm::vec3(0, float(32768 / 65535.0), float(13107 / 65535.0)));
}

TEST(GltfLoader, NormalizedByteClampsAtMinusOne) {
  Builder b;
  const int v = b.view(std::vector<int8_t>{0, 0, 0, 0, -128, 127, 0, 0, 0, -127, 64, 0}, 4);
  b.single({{"attributes", {{"POSITION", b.accessor(v, kByte, "VEC3", 3, true)}}}});
  const Scene s = load(b, "bytes");
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.meshes[0].positions[1], glm::vec3(-1, 1, 0));
  EXPECT_EQ(s.meshes[0].positions[2], glm::vec3(0, -1, float(64 / 127.0)));
}

TEST(GltfLoader, UByteAndUShortIndices) {
  for (int type : {kUByte, kUShort, kUInt}) {
    SCOPED_TRACE(type);
    Builder b;
    const int pos = b.positions({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0});
    int view = -1;
    if (type == kUByte) view = b.view(std::vector<uint8_t>{0, 1, 2, 0, 2, 3});
    if (type == kUShort) view = b.view(std::vector<uint16_t>{0, 1, 2, 0, 2, 3});
    if (type == kUInt) view = b.view(std::vector<uint32_t>{0, 1, 2, 0, 2, 3});
    b.single(
        {{"attributes", {{"POSITION", pos}}}, {"indices", b.accessor(view, type, "SCALAR", 6)}});
    const Scene s = load(b, "indices" + std::to_string(type));
    ASSERT_EQ(s.meshes.size(), 1u);
    ASSERT_EQ(s.meshes[0].triangles.size(), 2u);
    EXPECT_EQ(s.meshes[0].triangles[0], glm::uvec3(0, 1, 2));
    EXPECT_EQ(s.meshes[0].triangles[1], glm::uvec3(0, 2, 3));
  }
}

TEST(GltfLoader, InterleavedAttributes) {
  Builder b;
  // position, normal per vertex: 24-byte stride.
  const int v =
      b.view(std::vector<float>{0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 1, 0, 1, 0, 0, 0, 1}, 24);
  const int pos = b.accessor(v, kFloat, "VEC3", 3);
  const int nor = b.accessor(v, kFloat, "VEC3", 3, false, 12);
  b.single({{"attributes", {{"POSITION", pos}, {"NORMAL", nor}}}});
  const Scene s = load(b, "interleaved");
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.meshes[0].positions[1], glm::vec3(1, 0, 0));
  EXPECT_EQ(s.meshes[0].positions[2], glm::vec3(0, 1, 0));
  ASSERT_EQ(s.meshes[0].normals.size(), 3u);
  EXPECT_EQ(s.meshes[0].normals[2], glm::vec3(0, 0, 1));
}

TEST(GltfLoader, NodeChainTranslatesThenScales) {
  Builder b;
  b.single({{"attributes", {{"POSITION", b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0})}}}},
           {{"scale", {2, 2, 2}}});
  // A parent above the mesh node: translate (1, 2, 3).
  b.doc["nodes"].push_back({{"translation", {1, 2, 3}}, {"children", {0}}});
  b.doc["scenes"][0]["nodes"] = {1};
  const Scene s = load(b, "chain");
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.meshes[0].positions[0], glm::vec3(1, 2, 3));
  EXPECT_EQ(s.meshes[0].positions[1], glm::vec3(3, 2, 3));
  EXPECT_EQ(s.meshes[0].positions[2], glm::vec3(1, 4, 3));
}

TEST(GltfLoader, NegativeScaleFlipsWinding) {
  for (double sx : {1.0, -1.0}) {
    Builder b;
    b.single({{"attributes", {{"POSITION", b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0})}}}},
             {{"scale", {sx, 1, 1}}});
    const Scene s = load(b, "mirror");
    ASSERT_EQ(s.meshes.size(), 1u);
    const glm::uvec3 t = s.meshes[0].triangles[0];
    EXPECT_EQ(t, sx > 0 ? glm::uvec3(0, 1, 2) : glm::uvec3(0, 2, 1));
    // Mirrored, the surface still faces +z: its front side is kept.
    EXPECT_FLOAT_EQ(faceNormal(s.meshes[0], t).z, 1.0f);
  }
}

TEST(GltfLoader, AccessorPastItsBufferViewIsAnError) {
  Builder b;
  const int v = b.view(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0});
  b.single({{"attributes", {{"POSITION", b.accessor(v, kFloat, "VEC3", 4)}}}});
  const std::string e = loadError(b, "overrun");
  EXPECT_CONTAINS(e, "accessors[0]");
  EXPECT_CONTAINS(e, "bufferViews[0]");
}

TEST(GltfLoader, IndexOutOfRangeIsAnError) {
  Builder b;
  const int pos = b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  b.single(
      {{"attributes", {{"POSITION", pos}}},
       {"indices", b.accessor(b.view(std::vector<uint8_t>{0, 1, 3, 0}), kUByte, "SCALAR", 3)}});
  EXPECT_CONTAINS(loadError(b, "badindex"), "meshes[0].primitives[0].indices");
}

TEST(GltfLoader, UnsupportedRequiredExtensionIsAnError) {
  Builder b;
  b.doc["extensionsUsed"] = {"KHR_draco_mesh_compression"};
  b.doc["extensionsRequired"] = {"KHR_draco_mesh_compression"};
  b.single({{"attributes", {{"POSITION", b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0})}}}});
  EXPECT_CONTAINS(loadError(b, "required"), "KHR_draco_mesh_compression");
}

TEST(GltfLoader, OverflowingTransformIsAnError) {
  // JSON has no infinity (tinygltf refuses 1e400), but finite scales can compose to one.
  Builder b;
  b.single({{"attributes", {{"POSITION", b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0})}}}},
           {{"scale", {1e300, 1, 1}}});
  b.doc["nodes"].push_back({{"scale", {1e300, 1, 1}}, {"children", {0}}});
  b.doc["scenes"][0]["nodes"] = {1};
  EXPECT_CONTAINS(loadError(b, "overflow"), "nodes[0]");
  EXPECT_CONTAINS(loadError(b, "overflow"), "non-finite");
  b.doc["nodes"][0]["scale"] = {1e-300, 1, 1};  // 1e300 · 1e-300: fine
  EXPECT_EQ(loadError(b, "fine"), "(no error)");
}

TEST(GltfLoader, NonAffineMatrixIsAnError) {
  Builder b;
  b.single({{"attributes", {{"POSITION", b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0})}}}},
           {{"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0.5, 0, 0, 0, 1}}});
  EXPECT_CONTAINS(loadError(b, "projective"), "nodes[0].matrix");
}

TEST(GltfLoader, NodeCycleIsAnError) {
  Builder b;
  b.single({{"attributes", {{"POSITION", b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0})}}}},
           {{"children", {1}}});
  b.doc["nodes"].push_back({{"children", {0}}});
  EXPECT_CONTAINS(loadError(b, "cycle"), "cycle");
}

TEST(GltfLoader, PointsAndLinesAreSkippedWithOneWarning) {
  Builder b;
  const int pos = b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  b.single({{"attributes", {{"POSITION", pos}}}});
  b.doc["meshes"][0]["primitives"].push_back({{"attributes", {{"POSITION", pos}}}, {"mode", 0}});
  b.doc["meshes"][0]["primitives"].push_back({{"attributes", {{"POSITION", pos}}}, {"mode", 1}});
  std::vector<std::string> warnings;
  const Scene s = load(b, "modes", &warnings);
  EXPECT_EQ(s.triangleCount(), 1u);
  size_t modeWarnings = 0;
  for (const auto& w : warnings) modeWarnings += w.find("point and line") != std::string::npos;
  EXPECT_EQ(modeWarnings, 1u);
}

// The loader's repairs: each is named by its glTF path in a warning, and its effect is the one
// the warning states.
namespace {

const std::vector<float> kTriangle = {0, 0, 0, 1, 0, 0, 0, 1, 0};

size_t warningsContaining(const std::vector<std::string>& warnings, const std::string& text) {
  return size_t(std::count_if(warnings.begin(), warnings.end(), [&](const std::string& w) {
    return w.find(text) != std::string::npos;
  }));
}

}  // namespace

TEST(GltfLoader, ZeroOrNonFiniteNormalsAreDroppedWithAWarning) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (const float bad : {0.0f, nan}) {
    SCOPED_TRACE(bad);
    Builder b;
    const int normals =
        b.accessor(b.view(std::vector<float>{0, 0, 1, 0, 0, 1, bad, 0, bad}), kFloat, "VEC3", 3);
    b.single({{"attributes", {{"POSITION", b.positions(kTriangle)}, {"NORMAL", normals}}}});
    std::vector<std::string> warnings;
    const Scene s = load(b, "bad_normals", &warnings);
    ASSERT_EQ(s.meshes.size(), 1u);
    EXPECT_TRUE(s.meshes[0].normals.empty());  // geometric normals used
    EXPECT_EQ(
        warningsContaining(warnings,
                           "meshes[0].primitives[0].attributes.NORMAL: non-finite or zero normals; "
                           "geometric normals used"),
        1u);
  }
  // The same file with good normals keeps them, silently: the check is on the values.
  Builder b;
  const int normals =
      b.accessor(b.view(std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1}), kFloat, "VEC3", 3);
  b.single({{"attributes", {{"POSITION", b.positions(kTriangle)}, {"NORMAL", normals}}}});
  std::vector<std::string> warnings;
  const Scene s = load(b, "good_normals", &warnings);
  EXPECT_EQ(s.meshes[0].normals.size(), 3u);
  EXPECT_EQ(warningsContaining(warnings, "NORMAL"), 0u);
}

TEST(GltfLoader, NegativeOrNonFiniteColoursAreIgnoredWithAWarning) {
  for (const float bad : {-0.5f, std::numeric_limits<float>::infinity()}) {
    SCOPED_TRACE(bad);
    Builder b;
    const int colours =
        b.accessor(b.view(std::vector<float>{1, 0, 0, 0, 1, 0, 0, bad, 1}), kFloat, "VEC3", 3);
    b.single({{"attributes", {{"POSITION", b.positions(kTriangle)}, {"COLOR_0", colours}}}});
    std::vector<std::string> warnings;
    const Scene s = load(b, "bad_colours", &warnings);
    ASSERT_EQ(s.meshes.size(), 1u);
    EXPECT_TRUE(s.meshes[0].colors.empty());
    EXPECT_EQ(
        warningsContaining(warnings,
                           "meshes[0].primitives[0].attributes.COLOR_0: negative or non-finite "
                           "colours; COLOR_0 ignored"),
        1u);
  }
  Builder b;
  const int colours =
      b.accessor(b.view(std::vector<float>{1, 0, 0, 0, 1, 0, 0, 0.5f, 1}), kFloat, "VEC3", 3);
  b.single({{"attributes", {{"POSITION", b.positions(kTriangle)}, {"COLOR_0", colours}}}});
  std::vector<std::string> warnings;
  const Scene s = load(b, "good_colours", &warnings);
  ASSERT_EQ(s.meshes[0].colors.size(), 3u);
  EXPECT_EQ(s.meshes[0].colors[2], Color(0, 0.5f, 1));
  EXPECT_EQ(warningsContaining(warnings, "COLOR_0"), 0u);
}

TEST(GltfLoader, NonFiniteTextureCoordinatesBecomeZeroWithAWarning) {
  const float nan = std::numeric_limits<float>::quiet_NaN(),
              inf = std::numeric_limits<float>::infinity();
  Builder b;
  const int uv = b.accessor(b.view(std::vector<float>{0.25f, 0.5f, nan, 0.75f, 1.0f, -inf}), kFloat,
                            "VEC2", 3);
  b.single({{"attributes", {{"POSITION", b.positions(kTriangle)}, {"TEXCOORD_0", uv}}}});
  std::vector<std::string> warnings;
  const Scene s = load(b, "bad_uv", &warnings);
  ASSERT_EQ(s.meshes.size(), 1u);
  const auto& t = s.meshes[0].texcoords[0];
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[0], glm::vec2(0.25f, 0.5f));  // the finite ones kept
  EXPECT_EQ(t[1], glm::vec2(0.0f, 0.75f));
  EXPECT_EQ(t[2], glm::vec2(1.0f, 0.0f));
  EXPECT_EQ(warningsContaining(warnings,
                               "meshes[0].primitives[0].attributes.TEXCOORD_0: non-finite texture "
                               "coordinates replaced by 0"),
            1u);
}

TEST(GltfLoader, PointAndLinePrimitivesAreSkippedAndNamed) {
  Builder b;
  const int pos = b.positions(kTriangle);
  b.single({{"attributes", {{"POSITION", pos}}}, {"mode", 1}});  // lines only
  b.doc["meshes"][0]["primitives"].push_back({{"attributes", {{"POSITION", pos}}}, {"mode", 0}});
  std::vector<std::string> warnings;
  const Scene s = load(b, "lines_only", &warnings);
  EXPECT_EQ(s.triangleCount(), 0u);
  // once per mesh
  EXPECT_EQ(warningsContaining(warnings, "meshes[0]: point and line primitives skipped"), 1u);
}

TEST(GltfLoader, SingularInstanceTransformIsSkippedWithAWarning) {
  // One mesh placed by three nodes (so instanced): node 1 squashes it flat, and only it is dropped.
  Builder b;
  b.single({{"attributes", {{"POSITION", b.positions(kTriangle)}}}});
  b.doc["nodes"].push_back({{"mesh", 0}, {"scale", {1.0, 0.0, 1.0}}, {"translation", {3, 0, 0}}});
  b.doc["nodes"].push_back({{"mesh", 0}, {"translation", {-3, 0, 0}}});
  b.doc["scenes"][0]["nodes"] = {0, 1, 2};
  std::vector<std::string> warnings;
  const Scene s = load(b, "singular", &warnings);
  ASSERT_EQ(s.instances.size(), 2u);
  EXPECT_EQ(s.instanceTransform(1).pointToWorld({0, 0, 0}).x, -3.0);  // node 2's placement kept
  EXPECT_EQ(warningsContaining(warnings,
                               "nodes[1]: a singular instance transform; that placement skipped"),
            1u);
  EXPECT_EQ(warningsContaining(warnings, "singular"), 1u);
}

// --scene and --camera through the library: the file's default scene and first placed camera,
// or those chosen by index or name (a name first, else the index it spells).
TEST(GltfLoader, SceneAndCameraChosenByIndexAndName) {
  Builder b = twoScenesTwoCameras();
  const auto pick = [&](const GltfLoadOptions& options) {
    return load(b, "choose", nullptr, options);
  };
  const Scene byDefault = pick({});
  EXPECT_EQ(byDefault.triangleCount(), 1u);
  EXPECT_EQ(byDefault.camera.from, glm::vec3(0, 0, 5));
  const Scene second = pick({.scene = 1});
  EXPECT_EQ(second.triangleCount(), 2u);
  EXPECT_EQ(second.camera.from, glm::vec3(5, 0, 0));  // the one camera scene 1 places
  for (const char* side : {"side", "1"}) {
    const Scene s = pick({.camera = side});
    EXPECT_EQ(s.triangleCount(), 1u) << side;
    EXPECT_EQ(s.camera.from, glm::vec3(5, 0, 0)) << side;
    // looking along −x
    EXPECT_NEAR(glm::normalize(s.camera.to - s.camera.from).x, -1.0f, 1e-6f) << side;
  }
  for (const char* front : {"front", "0"})
    EXPECT_EQ(pick({.camera = front}).camera.from, glm::vec3(0, 0, 5)) << front;
  EXPECT_EQ(pick({.scene = 1, .camera = "side"}).triangleCount(), 2u);
  EXPECT_CONTAINS(loadError(b, "choose", {.scene = 2}), "scene 2 does not exist (2 scenes)");
  EXPECT_CONTAINS(loadError(b, "choose", {.scene = -1}), "scene -1 does not exist");
  EXPECT_CONTAINS(loadError(b, "choose", {.camera = "top"}),
                  "no camera named or numbered \"top\" (2 cameras)");
  EXPECT_CONTAINS(loadError(b, "choose", {.camera = "2"}), "no camera named or numbered \"2\"");
  EXPECT_CONTAINS(loadError(b, "choose", {.scene = 1, .camera = "front"}),
                  "cameras[0]: no node of the scene places this camera");
}

TEST(GltfLoader, MaterialRule) {
  Builder b;
  b.doc["extensionsUsed"] = {"KHR_materials_transmission", "KHR_materials_ior",
                             "KHR_materials_emissive_strength"};
  b.doc["materials"] =
      Json::array({{{"pbrMetallicRoughness",
                     {{"baseColorFactor", {0.5, 0.25, 1.0, 1.0}},
                      {"metallicFactor", 0.0},
                      {"roughnessFactor", 0.5}}}},
                   {{"pbrMetallicRoughness",
                     {{"baseColorFactor", {1.0, 0.5, 0.5, 1.0}}, {"metallicFactor", 1.0}}}},
                   {{"pbrMetallicRoughness", {{"metallicFactor", 0.0}}},
                    {"emissiveFactor", {1.0, 0.5, 0.0}},
                    {"extensions",
                     {{"KHR_materials_transmission", {{"transmissionFactor", 0.75}}},
                      {"KHR_materials_ior", {{"ior", 1.33}}},
                      {"KHR_materials_emissive_strength", {{"emissiveStrength", 4.0}}}}}},
                   {{"pbrMetallicRoughness", {{"metallicRoughnessTexture", {{"index", 0}}}}},
                    {"emissiveFactor", {1, 1, 1}},
                    {"emissiveTexture", {{"index", 0}}}},
                   {{"pbrMetallicRoughness",
                     {{"baseColorFactor", {1.0, 1.0, 1.0, 0.25}}, {"metallicFactor", 0.0}}},
                    {"alphaMode", "BLEND"}}});
  b.doc["textures"] = Json::array({Json::object()});
  b.single(
      {{"attributes", {{"POSITION", b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0})}}}, {"material", 0}});
  std::vector<std::string> warnings;
  const Scene s = load(b, "materials", &warnings);
  for (const auto& w : warnings)  // every glTF texture kind is used: none is reported as ignored
    EXPECT_EQ(w.find("texture ignored"), std::string::npos) << w;
  ASSERT_EQ(s.materials.size(), 6u);
  EXPECT_EQ(s.meshes[0].material, 1u);
  const Material& dflt = s.materials[0];  // glTF default: metallic 1, so a white mirror
  EXPECT_EQ(dflt.diffuse, Color(0.0f));
  EXPECT_EQ(dflt.reflect, Color(1.0f));
  const Material& plastic = s.materials[1];
  EXPECT_EQ(plastic.diffuse, Color(0.5f, 0.25f, 1.0f));
  EXPECT_EQ(plastic.specular, Color(0.04f));
  EXPECT_EQ(plastic.reflect, Color(0.0f));
  EXPECT_FLOAT_EQ(plastic.shininess, 30.0f);  // 2 / 0.5⁴ − 2
  const Material& metal = s.materials[2];
  EXPECT_EQ(metal.diffuse, Color(0.0f));
  EXPECT_EQ(metal.reflect, Color(1.0f, 0.5f, 0.5f));
  EXPECT_FLOAT_EQ(metal.shininess, 1.0f);
  const Material& glass = s.materials[3];
  EXPECT_EQ(glass.transmit, Color(0.75f));
  EXPECT_EQ(glass.diffuse, Color(0.25f));
  EXPECT_FLOAT_EQ(glass.ior, 1.33f);
  EXPECT_EQ(glass.emission, Color(4.0f, 2.0f, 0.0f));
  // Textures without a source: the factors alone, metallicFactor's default 1 included (a mirror).
  const Material& textured = s.materials[4];
  EXPECT_FALSE(textured.emissionTexture.valid());
  EXPECT_FALSE(textured.metallicRoughnessTexture.valid());
  EXPECT_EQ(textured.diffuse, Color(0.0f));
  EXPECT_EQ(textured.reflect, Color(1.0f));
  EXPECT_EQ(textured.emission, Color(1.0f));
  const Material& blend = s.materials[5];  // coverage applies per hit: k_t = 1 − α, the rest × α
  EXPECT_EQ(blend.alphaMode, AlphaMode::Blend);
  EXPECT_FLOAT_EQ(blend.alpha, 0.25f);
  EXPECT_FLOAT_EQ(blend.ior, 1.0f);
  SurfaceInteraction si;
  si.material = 5;
  const SurfaceMaterial at = evaluateMaterial(s, si, false);
  EXPECT_EQ(at.kt, Color(0.75f));
  EXPECT_EQ(at.kd, Color(0.25f));
}

TEST(GltfLoader, PunctualLightsAndCamera) {
  Builder b;
  b.doc["extensionsUsed"] = {"KHR_lights_punctual"};
  b.doc["extensions"] = {
      {"KHR_lights_punctual",
       {{"lights",
         Json::array({{{"type", "point"}, {"intensity", 2.0}, {"color", {1.0, 0.5, 0.25}}},
                      {{"type", "directional"}, {"intensity", 3.0}}})}}}};
  b.doc["cameras"] =
      Json::array({{{"type", "perspective"},
                    {"perspective", {{"yfov", 0.5}, {"znear", 0.1}, {"aspectRatio", 2.0}}}}});
  b.single({{"attributes", {{"POSITION", b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0})}}}});
  b.doc["nodes"].push_back(
      {{"translation", {1, 2, 3}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  // Rotated 90° about +x: −z turns to +y... so the light travels up.
  b.doc["nodes"].push_back({{"rotation", {std::sqrt(0.5), 0, 0, std::sqrt(0.5)}},
                            {"extensions", {{"KHR_lights_punctual", {{"light", 1}}}}}});
  b.doc["nodes"].push_back({{"translation", {0, 0, 10}}, {"camera", 0}});
  b.doc["scenes"][0]["nodes"] = {0, 1, 2, 3};
  const Scene s = load(b, "lights");
  ASSERT_EQ(s.lights.size(), 2u);
  const auto& p = std::get<PointLight>(s.lights[0]);
  EXPECT_EQ(p.position, glm::vec3(1, 2, 3));
  EXPECT_EQ(p.attenuation, glm::vec3(0, 0, 1));
  EXPECT_FLOAT_EQ(p.intensity.y, 1.0f / float(M_PI));
  const auto& d = std::get<DirectionalLight>(s.lights[1]);
  EXPECT_NEAR(d.direction.y, 1.0f, 1e-6f);
  EXPECT_EQ(s.camera.from, glm::vec3(0, 0, 10));
  EXPECT_NEAR(s.camera.fovY, 0.5f * 180.0f / float(M_PI), 1e-4f);
  EXPECT_EQ(s.image.width, 640);
  EXPECT_EQ(s.image.height, 320);
}

TEST(GltfLoader, NoCameraNoLightStillRenders) {
  Builder b;
  b.doc["materials"] = Json::array({{{"pbrMetallicRoughness", {{"metallicFactor", 0.0}}}}});
  b.single({{"attributes", {{"POSITION", b.positions({-1, -1, 0, 1, -1, 0, 0, 1, 0})}}},
            {"material", 0}},
           {{"translation", {5, 5, -5}}});
  const Scene s = load(b, "defaults");
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(s.camera.to, glm::vec3(5, 5, -5));
  EXPECT_GT(s.camera.from.z, -5.0f);
  const RenderCheck check = renderSmall(s);
  EXPECT_TRUE(check.finite);
  EXPECT_GT(check.differing, 64u * 48u / 10u);
}

// Pixels of two 64×48 renders differing by more than 1e-3 in any channel.
size_t pixelsApart(Scene a, Scene b) {
  for (Scene* s : {&a, &b}) s->image.width = 64, s->image.height = 48;
  const EmbreeIntersector ia(a), ib(b);
  const Framebuffer fa = render(a, ia).image, fb = render(b, ib).image;
  size_t apart = 0;
  for (size_t i = 0; i < fa.pixels.size(); ++i) {
    const Color d = glm::abs(fa.pixels[i] - fb.pixels[i]);
    if (std::max({d.x, d.y, d.z}) > 1e-3f) ++apart;
  }
  return apart;
}

// Two triangles (a tent over the xz plane) and, when `cameraAt` is given, a camera node looking
// down −z from there; every node under one root translated by `offset`.
// `bogusBounds` gives POSITION a min/max of 1e30 … 3e30, which the loader must not trust.
Builder tentScene(const glm::dvec3& offset, std::optional<glm::dvec3> cameraAt,
                  bool bogusBounds = false) {
  Builder b;
  b.doc["materials"] = Json::array({{{"pbrMetallicRoughness", {{"metallicFactor", 0.0}}}}});
  const int pos = b.positions({-1, -0.5f, 0, 0, 0.7f, -0.4f, 1, -0.5f, 0, 0.3f, -0.6f, -0.8f});
  if (bogusBounds) {
    b.doc["accessors"][pos]["min"] = {1e30, 1e30, 1e30};
    b.doc["accessors"][pos]["max"] = {3e30, 3e30, 3e30};
  }
  const int ind = b.accessor(b.view(std::vector<uint16_t>{0, 1, 2, 1, 3, 2}), kUShort, "SCALAR", 6);
  Json primitive = {{"attributes", {{"POSITION", pos}}}, {"indices", ind}, {"material", 0}};
  b.doc["meshes"] = Json::array({{{"primitives", Json::array({primitive})}}});
  Json root = {{"translation", {offset.x, offset.y, offset.z}}, {"children", {1}}};
  Json meshNode = {{"mesh", 0}};
  b.doc["nodes"] = Json::array({root, meshNode});
  if (cameraAt) {
    b.doc["cameras"] =
        Json::array({{{"type", "perspective"}, {"perspective", {{"yfov", 0.9}, {"znear", 0.1}}}}});
    b.doc["nodes"].push_back(
        {{"translation", {cameraAt->x, cameraAt->y, cameraAt->z}}, {"camera", 0}});
    b.doc["nodes"][0]["children"].push_back(2);
  }
  b.doc["scenes"] = Json::array({{{"nodes", {0}}}});
  b.doc["scene"] = 0;
  return b;
}

TEST(GltfLoader, FarSceneIsRecentredOnItsCamera) {
  const glm::dvec3 far(3e6, -2e6, 1e6), eye(0.2, 0.1, 3.0);  // float's spacing at 3e6 is 0.25
  Builder nearFile = tentScene({0, 0, 0}, eye), farFile = tentScene(far, eye);
  const Scene nearScene = load(nearFile, "tent-near"), farScene = load(farFile, "tent-far");
  EXPECT_EQ(nearScene.origin, glm::dvec3(0.0));
  EXPECT_EQ(farScene.origin, far + eye);
  EXPECT_EQ(farScene.camera.from, glm::vec3(0.0f));
  ASSERT_EQ(farScene.meshes.size(), 1u);
  for (const glm::vec3& p : farScene.meshes[0].positions) EXPECT_LT(glm::length(p), 4.0f);
  const size_t recentred = pixelsApart(nearScene, farScene);
  EXPECT_LE(recentred, 2u);
  // The control: the same file in its own coordinates is visibly another picture.
  const fs::path file = farFile.write("tent-far-kept");
  std::vector<std::string> warnings;
  const Scene kept = loadGltf(file, warnings, {.root = glm::dmat4(1.0)});  // placed as written
  fs::remove(file);
  EXPECT_EQ(kept.origin, glm::dvec3(0.0));
  const size_t asWritten = pixelsApart(nearScene, kept);
  EXPECT_GT(asWritten, 64u * 48u / 20u);
  std::printf("at 3e6: %zu of 3072 pixels apart re-centred, %zu as written\n", recentred,
              asWritten);
}

TEST(GltfLoader, FarSceneWithoutACameraIsRecentredOnItsGeometry) {
  const glm::dvec3 far(-1e5, 4e5, 2.5e5);
  Builder nearFile = tentScene({0, 0, 0}, std::nullopt), farFile = tentScene(far, std::nullopt);
  const Scene nearScene = load(nearFile, "tent-near-nocam"),
              farScene = load(farFile, "tent-far-nocam");
  // The centre of the decoded positions' box (floats, so −0.6f, not −0.6), moved by the node.
  const glm::dvec3 lo(-1.0, double(-0.6f), double(-0.8f)), hi(1.0, double(0.7f), 0.0);
  const glm::dvec3 center = far + (0.5 * lo + 0.5 * hi);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(farScene.origin[k], center[k], 1e-9);
  EXPECT_EQ(nearScene.origin, glm::dvec3(0.0));
  const size_t apart = pixelsApart(nearScene, farScene);
  EXPECT_LE(apart, 2u);  // p − centre rounds to other floats than p: an edge pixel may flip
  std::printf("at 4e5 without a camera: %zu of 3072 pixels apart re-centred\n", apart);
}

TEST(GltfLoader, UnusedOrUnusableVerticesDoNotMoveTheScene) {
  // The tent near the origin, plus vertices no triangle uses: one far out, one NaN (first, where
  // a running min would keep it) and one infinite. Only the used, usable ones decide the centre.
  const float nan = std::numeric_limits<float>::quiet_NaN(),
              inf = std::numeric_limits<float>::infinity();
  Builder b;
  b.doc["materials"] = Json::array({{{"pbrMetallicRoughness", {{"metallicFactor", 0.0}}}}});
  const int pos = b.positions({nan, 0,    0,     -1,    -0.5f, 0, 0, 0.7f, -0.4f, 1, -0.5f,
                               0,   0.3f, -0.6f, -0.8f, 1e7f,  0, 0, inf,  0,     0});
  const int ind = b.accessor(b.view(std::vector<uint16_t>{1, 2, 3, 2, 4, 3}), kUShort, "SCALAR", 6);
  b.single({{"attributes", {{"POSITION", pos}}}, {"indices", ind}, {"material", 0}});
  const Scene s = load(b, "tent-stray-vertices");
  EXPECT_EQ(s.origin, glm::dvec3(0.0));
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.meshes[0].triangles.size(), 2u);
  EXPECT_EQ(s.meshes[0].positions[1], glm::vec3(-1, -0.5f, 0));  // kept as written
  // The same moved to 1e7: re-centred on the tent alone (x spacing there is 1: the .5 would be
  // lost).
  Builder far;
  far.doc["materials"] = b.doc["materials"];
  const int fpos = far.positions({nan, 0,    0,     -1,    -0.5f, 0, 0, 0.7f, -0.4f, 1, -0.5f,
                                  0,   0.3f, -0.6f, -0.8f, 3e7f,  0, 0, inf,  0,     0});
  const int find =
      far.accessor(far.view(std::vector<uint16_t>{1, 2, 3, 2, 4, 3}), kUShort, "SCALAR", 6);
  far.single({{"attributes", {{"POSITION", fpos}}}, {"indices", find}, {"material", 0}},
             {{"translation", {1e7, 0, 0}}});
  const Scene moved = load(far, "tent-stray-vertices-far");
  EXPECT_NEAR(moved.origin.x, 1e7, 1e-6);
  EXPECT_NEAR(moved.origin.y, 0.5 * (double(-0.6f) + double(0.7f)), 1e-12);
  ASSERT_EQ(moved.meshes.size(), 1u);
  EXPECT_NEAR(moved.meshes[0].positions[1].x, -1.0f, 1e-6f);
}

TEST(GltfLoader, AccessorBoundsDoNotMoveTheScene) {
  // min/max of 1e30 … 3e30 over vertices near the origin: the decoded positions decide, not the
  // file's claim.
  Builder bogus = tentScene({0, 0, 0}, std::nullopt, /*bogusBounds=*/true);
  const Scene s = load(bogus, "tent-bogus-bounds");
  EXPECT_EQ(s.origin, glm::dvec3(0.0));
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.meshes[0].triangles.size(), 2u);
  // Normalised uint16 positions keep min/max in the raw range (0 … 65535); the decoded quad is
  // the unit square, so nothing is far out.
  Builder q;
  q.doc["extensionsUsed"] = {"KHR_mesh_quantization"};
  q.doc["extensionsRequired"] = {"KHR_mesh_quantization"};
  const int pos = q.accessor(
      q.view(std::vector<uint16_t>{0, 0, 0, 0, 65535, 0, 0, 0, 0, 65535, 0, 0, 65535, 65535, 0, 0},
             8),
      kUShort, "VEC3", 4, /*normalized=*/true);
  q.doc["accessors"][pos]["min"] = {0, 0, 0};
  q.doc["accessors"][pos]["max"] = {65535, 65535, 0};
  const int ind = q.accessor(q.view(std::vector<uint16_t>{0, 1, 2, 1, 3, 2}), kUShort, "SCALAR", 6);
  q.single({{"attributes", {{"POSITION", pos}}}, {"indices", ind}});
  const Scene quantized = load(q, "quantized-bounds");
  EXPECT_EQ(quantized.origin, glm::dvec3(0.0));
  ASSERT_EQ(quantized.meshes.size(), 1u);
  for (const glm::vec3& p : quantized.meshes[0].positions) EXPECT_LE(glm::length(p), 1.5f);
}

// A JSON scene far out (re-centred on its camera) placing a glTF file whose own node puts the
// geometry there: the file's node and the JSON's re-centring compose in double, so the render
// matches the same file and camera near the origin.
TEST(GltfLoader, FarGltfPlacedByAFarJsonSceneKeepsItsPrecision) {
  const glm::dvec3 far(3e6, -2e6, 1e6), eye(0.2, 0.1, 3.0);
  auto sceneAt = [&](const glm::dvec3& offset, const std::string& name) {
    Builder b = tentScene(offset, std::nullopt);
    const fs::path gltf = b.write(name);
    const fs::path json =
        gltf.parent_path() / ("rt_gltf_" + std::to_string(::getpid()) + "_" + name + ".json");
    const glm::dvec3 from = offset + eye, to = offset + eye - glm::dvec3(0, 0, 1);
    std::ofstream(json)
        << Json{{"camera",
                 {{"from", {from.x, from.y, from.z}}, {"to", {to.x, to.y, to.z}}, {"fov_y", 51.6}}},
                {"lights",
                 Json::array({{{"type", "point"}, {"position", {from.x, from.y, from.z}}}})},
                {"objects", Json::array({{{"type", "mesh"}, {"file", gltf.filename().string()}}})}}
               .dump();
    std::vector<std::string> warnings;
    Scene s = loadScene(json, warnings);
    fs::remove(gltf);
    fs::remove(json);
    return s;
  };
  const Scene nearScene = sceneAt({0, 0, 0}, "json-tent-near"),
              farScene = sceneAt(far, "json-tent-far");
  EXPECT_EQ(nearScene.origin, glm::dvec3(0.0));
  EXPECT_EQ(farScene.origin, far + eye);
  const size_t apart = pixelsApart(nearScene, farScene);
  EXPECT_LE(apart, 2u);  // p − eye rounds to other floats than p: an edge pixel may flip
  std::printf("JSON at 3e6 placing a glTF at 3e6: %zu of 3072 pixels apart\n", apart);
}

TEST(GltfLoader, JsonSceneLoadsGltfDirectlyAndAsAMeshObject) {
  Builder b;
  b.doc["materials"] = Json::array(
      {{{"name", "red"},
        {"pbrMetallicRoughness", {{"baseColorFactor", {1, 0, 0, 1}}, {"metallicFactor", 0.0}}}}});
  b.single(
      {{"attributes", {{"POSITION", b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0})}}}, {"material", 0}});
  const fs::path gltf = b.write("wired");
  const fs::path dir = gltf.parent_path();
  const fs::path json = dir / ("rt_gltf_" + std::to_string(::getpid()) + "_wired.json");
  std::ofstream(json)
      << Json{{"materials", {{"white", {{"diffuse", {1, 1, 1}}}}}},
              {"objects",
               {{{"type", "mesh"},
                 {"file", gltf.filename().string()},
                 {"transform", Json::array({{{"translate", {10, 0, 0}}}})}},
                {{"type", "mesh"}, {"file", gltf.filename().string()}, {"material", "white"}}}}}
             .dump();
  std::vector<std::string> warnings;
  Scene direct, viaJson;
  std::string error;
  try {
    direct = loadScene(gltf, warnings);
    viaJson = loadScene(json, warnings);
  } catch (const InputError& e) {
    error = e.what();
  }
  fs::remove(gltf);
  fs::remove(json);
  ASSERT_EQ(error, "");
  EXPECT_EQ(direct.triangleCount(), 1u);
  ASSERT_EQ(viaJson.meshes.size(), 2u);
  EXPECT_EQ(viaJson.meshes[0].positions[1], glm::vec3(11, 0, 0));
  EXPECT_EQ(viaJson.meshes[0].objectId, 0u);
  EXPECT_EQ(viaJson.meshes[1].objectId, 1u);
  const uint32_t red = viaJson.meshes[0].material;
  ASSERT_LT(red, viaJson.materialNames.size());
  EXPECT_CONTAINS(viaJson.materialNames[red], ":red");
  EXPECT_EQ(viaJson.materials[red].diffuse, Color(1, 0, 0));
  EXPECT_EQ(viaJson.materialNames[viaJson.meshes[1].material], "white");
}

}  // namespace
