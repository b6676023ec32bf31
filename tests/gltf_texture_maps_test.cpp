// glTF's normal, occlusion and metallic-roughness textures and its sampler filters as the loader
// reads them: which images are decoded how, the filters each sampler names, TANGENT placed with
// its mesh, and tangents generated where the file has none.
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "gltf_builder.h"
#include "image_encoders.h"
#include "mip_pyramid.h"
#include "scene_loader.h"
#include "temp_dir.h"
#include "texture_sampling.h"

using namespace rt;
using namespace rt::test;

namespace {

std::string pngOf(int width, int height, const Bytes& rgb) {
  PngSpec spec;
  spec.width = width;
  spec.height = height;
  const Bytes png = encodePng(spec, rgb);
  return std::string(png.begin(), png.end());
}

// A quad facing +z with TEXCOORD_0, NORMAL and optionally TANGENT, material 0.
Json quad(Builder& b, bool tangents, float w = 1.0f) {
  const int pos = b.positions({-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0});
  const int ind = b.accessor(b.view(std::vector<uint16_t>{0, 1, 2, 0, 2, 3}), kUShort, "SCALAR", 6);
  Json prim = {{"attributes", {{"POSITION", pos}}}, {"indices", ind}, {"material", 0}};
  prim["attributes"]["TEXCOORD_0"] =
      b.accessor(b.view(std::vector<float>{0, 1, 1, 1, 1, 0, 0, 0}), kFloat, "VEC2", 4);
  prim["attributes"]["NORMAL"] =
      b.accessor(b.view(std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1}), kFloat, "VEC3", 4);
  if (tangents)
    prim["attributes"]["TANGENT"] =
        b.accessor(b.view(std::vector<float>{1, 0, 0, w, 1, 0, 0, w, 1, 0, 0, w, 1, 0, 0, w}),
                   kFloat, "VEC4", 4);
  return prim;
}

void oneImage(Builder& b, const Json& sampler = Json::object()) {
  b.doc["images"] =
      Json::array({{{"uri", "data:image/png;base64," + base64(pngOf(1, 1, {128, 64, 255}))}}});
  b.doc["samplers"] = Json::array({sampler});
  b.doc["textures"] = Json::array({{{"source", 0}, {"sampler", 0}}});
}

TEST(GltfTextureMaps, OneImageUsedAsColourAndAsDataIsDecodedBothWays) {
  Builder b;
  oneImage(b);
  b.doc["materials"] = Json::array(
      {{{"pbrMetallicRoughness",
         {{"baseColorTexture", {{"index", 0}}}, {"metallicRoughnessTexture", {{"index", 0}}}}},
        {"normalTexture", {{"index", 0}, {"scale", 0.5}}},
        {"occlusionTexture", {{"index", 0}, {"strength", 0.25}}}}});
  b.single(quad(b, true));
  std::vector<std::string> warnings;
  const Scene s = load(b, "both-ways", &warnings);
  ASSERT_EQ(s.images.size(), 2u);  // once as sRGB colour, once as linear data
  const Material& m = s.materials[1];
  const glm::vec4 colour = s.images[size_t(m.diffuseTexture.image)].texels[0];
  const glm::vec4 data = s.images[size_t(m.normalTexture.image)].texels[0];
  EXPECT_FLOAT_EQ(colour.r, srgbToLinear(128.0f / 255.0f));
  EXPECT_FLOAT_EQ(data.r, 128.0f / 255.0f);
  EXPECT_FLOAT_EQ(data.g, 64.0f / 255.0f);
  EXPECT_EQ(m.normalTexture.image, m.occlusionTexture.image);
  EXPECT_EQ(m.normalTexture.image, m.metallicRoughnessTexture.image);
  EXPECT_FLOAT_EQ(m.normalScale, 0.5f);
  EXPECT_FLOAT_EQ(m.occlusionStrength, 0.25f);
  for (const auto& w : warnings) EXPECT_EQ(w.find("ignored"), std::string::npos) << w;
  // Decoded with its pyramid: 1 × 1 has none.
  EXPECT_EQ(s.images[0].levelCount(), 1);
}

TEST(GltfTextureMaps, SamplerFiltersAreReadAsWritten) {
  struct Case {
    Json sampler;
    TexelFilter mag, min;
    MipFilter mip;
  };
  const std::vector<Case> cases = {
      {Json::object(), TexelFilter::Linear, TexelFilter::Linear, MipFilter::Linear},
      {{{"magFilter", 9728}}, TexelFilter::Nearest, TexelFilter::Linear, MipFilter::Linear},
      {{{"minFilter", 9728}}, TexelFilter::Linear, TexelFilter::Nearest, MipFilter::None},
      {{{"minFilter", 9729}}, TexelFilter::Linear, TexelFilter::Linear, MipFilter::None},
      {{{"minFilter", 9984}}, TexelFilter::Linear, TexelFilter::Nearest, MipFilter::Nearest},
      {{{"minFilter", 9985}}, TexelFilter::Linear, TexelFilter::Linear, MipFilter::Nearest},
      {{{"minFilter", 9986}}, TexelFilter::Linear, TexelFilter::Nearest, MipFilter::Linear},
      {{{"minFilter", 9987}, {"magFilter", 9729}},
       TexelFilter::Linear,
       TexelFilter::Linear,
       MipFilter::Linear}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.sampler.dump());
    Builder b;
    oneImage(b, c.sampler);
    b.doc["materials"] =
        Json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
    b.single(quad(b, false));
    const TextureRef ref =
        load(b, "filters").materials[1].diffuseTexture;  // a copy: the scene is a temporary
    EXPECT_EQ(ref.magFilter, c.mag);
    EXPECT_EQ(ref.minFilter, c.min);
    EXPECT_EQ(ref.mipFilter, c.mip);
  }
  Builder b;
  oneImage(b, {{"minFilter", 1234}});
  b.doc["materials"] =
      Json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
  b.single(quad(b, false));
  const std::string error = loadError(b, "bad-filter");
  EXPECT_NE(error.find("samplers[0].minFilter"), std::string::npos) << error;
  EXPECT_NE(error.find("unknown filter 1234"), std::string::npos) << error;
}

TEST(GltfTextureMaps, TangentsAreReadOrGeneratedForNormalMapsOnly) {
  for (const bool given : {true, false}) {
    SCOPED_TRACE(given ? "TANGENT given" : "generated");
    Builder b;
    oneImage(b);
    b.doc["materials"] = Json::array({{{"normalTexture", {{"index", 0}}}}});
    b.single(quad(b, given, -1.0f));
    const Scene s = load(b, "tangents");
    ASSERT_EQ(s.meshes.size(), 1u);
    const TriangleMesh& m = s.meshes[0];
    if (given) {
      ASSERT_EQ(m.tangents.size(), 4u);
      EXPECT_TRUE(m.cornerTangents.empty());
      EXPECT_EQ(m.tangents[0], glm::vec4(1, 0, 0, -1));
    } else {
      EXPECT_TRUE(m.tangents.empty());
      ASSERT_EQ(m.cornerTangents.size(), 6u);
      // u along +x, v down the image along −y: B = N × T = +y points up the image, w = +1.
      for (const glm::vec4& t : m.cornerTangents) {
        EXPECT_NEAR(t.x, 1.0f, 1e-6);
        EXPECT_EQ(t.w, 1.0f);
      }
    }
  }
  // Without a normal texture, TANGENT is not even read.
  Builder b;
  oneImage(b);
  b.doc["materials"] =
      Json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
  b.single(quad(b, true));
  const Scene s = load(b, "no-normal-map");
  EXPECT_TRUE(s.meshes[0].tangents.empty());
  EXPECT_TRUE(s.meshes[0].cornerTangents.empty());
}

TEST(GltfTextureMaps, AMirroringNodeFlipsTheBitangentSign) {
  Builder b;
  oneImage(b);
  b.doc["materials"] = Json::array({{{"normalTexture", {{"index", 0}}}}});
  b.single(quad(b, true, 1.0f), {{"scale", {-1, 1, 1}}});
  const Scene s = load(b, "mirrored");
  ASSERT_EQ(s.meshes[0].tangents.size(), 4u);
  EXPECT_EQ(s.meshes[0].tangents[0], glm::vec4(-1, 0, 0, -1));  // x mirrored, w turned
}

TEST(GltfTextureMaps, BadTangentsAreReplacedAndAMissingTexcoordWarns) {
  Builder b;
  oneImage(b);
  b.doc["materials"] = Json::array({{{"normalTexture", {{"index", 0}}}}});
  Json prim = quad(b, false);
  prim["attributes"]["TANGENT"] =
      b.accessor(b.view(std::vector<float>(16, 0.0f)), kFloat, "VEC4", 4);  // all zero
  b.single(prim);
  std::vector<std::string> warnings;
  const Scene s = load(b, "zero-tangents", &warnings);
  EXPECT_TRUE(s.meshes[0].tangents.empty());
  EXPECT_EQ(s.meshes[0].cornerTangents.size(), 6u);
  bool warned = false;
  for (const auto& w : warnings)
    warned |= w.find("TANGENT: non-finite or zero") != std::string::npos;
  EXPECT_TRUE(warned);

  Builder c;
  oneImage(c);
  c.doc["materials"] = Json::array({{{"normalTexture", {{"index", 0}, {"texCoord", 1}}}}});
  c.single(quad(c, false));
  warnings.clear();
  const Scene t = load(c, "no-texcoord", &warnings);
  EXPECT_TRUE(t.meshes[0].cornerTangents.empty());
  warned = false;
  for (const auto& w : warnings) warned |= w.find("without TEXCOORD_1") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(GltfTextureMaps, AJsonSceneKeepsEveryMapOnItsOwnImage) {
  // A JSON material texture loads first; the glTF object's images follow it in Scene::images, and
  // every one of its five texture references moves with them.
  TempDir dir("rt_maps");
  dir.write("first.png", pngOf(1, 1, {10, 20, 30}));
  Builder b;
  b.doc["images"] =
      Json::array({{{"uri", "data:image/png;base64," + base64(pngOf(1, 1, {200, 100, 50}))}}});
  b.doc["samplers"] = Json::array({Json::object()});
  b.doc["textures"] = Json::array({{{"source", 0}, {"sampler", 0}}});
  b.doc["materials"] =
      Json::array({{{"normalTexture", {{"index", 0}}},
                    {"occlusionTexture", {{"index", 0}}},
                    {"pbrMetallicRoughness", {{"metallicRoughnessTexture", {{"index", 0}}}}}}});
  b.single(quad(b, true));
  const std::filesystem::path gltf = b.write("maps-in-json");
  std::filesystem::copy_file(gltf, dir.path() / "maps.gltf");
  std::filesystem::remove(gltf);
  dir.write("scene.json", R"({"materials": {"t": {"texture": {"file": "first.png"}}},
    "objects": [{"type": "sphere", "material": "t"}, {"type": "mesh", "file": "maps.gltf"}]})");
  std::vector<std::string> warnings;
  const Scene s = loadScene(dir.path() / "scene.json", warnings);
  ASSERT_EQ(s.images.size(), 2u);
  const Material* mapped = nullptr;
  for (const Material& m : s.materials)
    if (m.normalTexture.valid()) mapped = &m;
  ASSERT_NE(mapped, nullptr);
  for (const TextureRef* ref :
       {&mapped->normalTexture, &mapped->occlusionTexture, &mapped->metallicRoughnessTexture}) {
    ASSERT_LT(size_t(ref->image), s.images.size());
    EXPECT_FLOAT_EQ(s.images[size_t(ref->image)].texels[0].r, 200.0f / 255.0f);  // linear data
  }
}

TEST(GltfTextureMaps, AnInfiniteFootprintReadsThePyramidsTop) {
  TextureImage image;
  image.width = image.height = 4;
  image.texels.assign(16, glm::vec4(0.25f, 0.5f, 0.75f, 1.0f));
  image.texels[0] = glm::vec4(1.0f);
  buildMipPyramid(image);
  TextureRef ref;
  ref.image = 0;
  const float inf = std::numeric_limits<float>::infinity();
  for (const UvFootprint& f : {UvFootprint{glm::vec2(inf, inf), glm::vec2(inf, -inf)},
                               UvFootprint{glm::vec2(inf, 0.0f), glm::vec2(0.0f, 1.0f)},
                               UvFootprint{glm::vec2(1e30f, 1e30f), glm::vec2(1e30f, 0.0f)}}) {
    const glm::vec4 t = sampleTexture(image, ref, glm::vec2(0.3f, 0.6f), f, false);
    for (int c = 0; c < 4; ++c) {
      EXPECT_TRUE(std::isfinite(t[c]));
      EXPECT_FLOAT_EQ(t[c], mipLevel(image, 2).texels[0][c]);  // the 1 × 1 mean
    }
  }
}

}  // namespace
