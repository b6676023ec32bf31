// Broken glTF files refused with the file and the glTF path of what is wrong (nodes, instancing,
// lights, cameras, materials, textures, primitives, GLB framing), and the repairs the loader makes
// instead of refusing, each with its effect.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <string>
#include <variant>
#include <vector>

#include <glm/geometric.hpp>

#include "gltf_builder.h"
#include "gltf_loader.h"
#include "input_error.h"
#include "scene.h"

namespace {

namespace fs = std::filesystem;
using namespace rt;
using namespace rt::test;

#define EXPECT_CONTAINS(haystack, needle)                          \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) \
      << "expected to find: " << (needle) << "\n                in: " << (haystack)

const std::vector<float> kTriangle = {0, 0, 0, 1, 0, 0, 0, 1, 0};

size_t warningsWith(const std::vector<std::string>& warnings, const std::string& text) {
  return size_t(std::count_if(warnings.begin(), warnings.end(), [&](const std::string& w) {
    return w.find(text) != std::string::npos;
  }));
}

// One triangle placed by node 0 in scene 0.
Builder triangle() {
  Builder b;
  b.single({{"attributes", {{"POSITION", b.positions(kTriangle)}}}});
  return b;
}

// The error loading b gives, which must name the file, then `path`, then `reason`.
void expectError(Builder& b, const std::string& name, const std::string& path,
                 const std::string& reason, const GltfLoadOptions& options = {}) {
  EXPECT_CONTAINS(loadError(b, name, options), name + ".gltf: " + path + ": " + reason);
}

// ---- nodes ----

TEST(GltfErrors, NodeTransformsOfTheWrongLengthOrAZeroQuaternion) {
  Builder t = triangle();
  t.doc["nodes"][0]["translation"] = {1, 2};
  expectError(t, "translation2", "nodes[0].translation", "must have 3 numbers");
  Builder m = triangle();
  m.doc["nodes"][0]["matrix"] = Json::array({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0});
  expectError(m, "matrix15", "nodes[0].matrix", "must have 16 numbers");
  Builder r = triangle();
  r.doc["nodes"][0]["rotation"] = {0, 0, 0, 0};
  expectError(r, "zero_quaternion", "nodes[0].rotation", "zero quaternion");
}

TEST(GltfErrors, NodesThatDoNotExist) {
  Builder child = triangle();
  child.doc["nodes"][0]["children"] = {5};
  expectError(child, "missing_child", "nodes[0].children[0]", "node 5 does not exist");
  Builder root = triangle();
  root.doc["scenes"][0]["nodes"] = {0, 9};
  expectError(root, "missing_root", "scenes[0].nodes[1]", "node 9 does not exist");
  Builder scene = triangle();
  scene.doc["scene"] = 3;
  expectError(scene, "missing_scene", "scene", "3 does not exist");
}

TEST(GltfErrors, ARootListedTwiceHasTwoParents) {
  Builder b = triangle();
  b.doc["scenes"][0]["nodes"] = {0, 0};
  expectError(b, "root_twice", "nodes[0]", "has two parents (scenes.nodes[0] and scenes.nodes[1])");
}

TEST(GltfErrors, WithoutScenesEveryUnparentedNodeIsARoot) {
  // Nodes 0 and 2 are roots, node 1 is node 0's child: all three triangles are placed once.
  Builder b = triangle();
  b.doc["nodes"] = Json::array({{{"mesh", 0}, {"children", {1}}},
                                {{"mesh", 0}, {"translation", {0, 0, 2}}},
                                {{"mesh", 0}, {"translation", {0, 0, 4}}}});
  b.doc.erase("scenes");
  b.doc.erase("scene");
  const Scene s = load(b, "no_scenes");
  EXPECT_EQ(s.triangleCount(), 3u);
  // Placed three times, the mesh is instanced: each placement's translation, once.
  std::vector<double> z;
  for (const MeshInstance& i : s.instances)
    z.push_back(s.instanceTransform(i).pointToWorld({0, 0, 0}).z);
  std::sort(z.begin(), z.end());
  EXPECT_EQ(z, (std::vector<double>{0, 2, 4}));
}

// ---- EXT_mesh_gpu_instancing ----

// A triangle placed by node 0 with EXT_mesh_gpu_instancing's `extension` object.
Builder instanced(const Json& extension) {
  Builder b = triangle();
  b.doc["extensionsUsed"] = {"EXT_mesh_gpu_instancing"};
  b.doc["nodes"][0]["extensions"]["EXT_mesh_gpu_instancing"] = extension;
  return b;
}

TEST(GltfErrors, BrokenGpuInstancing) {
  const std::string at = "nodes[0].extensions.EXT_mesh_gpu_instancing";
  Builder none = instanced(Json::object());
  expectError(none, "instancing_none", at, "no attributes object");
  Builder notIndex = instanced({{"attributes", {{"TRANSLATION", "zero"}}}});
  expectError(notIndex, "instancing_string", at + ".attributes.TRANSLATION",
              "must be an accessor index");
  Builder empty = instanced({{"attributes", {{"_FEATURE_ID_0", 0}}}});
  expectError(empty, "instancing_empty", at + ".attributes",
              "none of TRANSLATION, ROTATION, SCALE");

  Builder counts = instanced(Json::object());
  const int two = counts.accessor(counts.view(std::vector<float>(6, 1.0f)), kFloat, "VEC3", 2);
  const int three = counts.accessor(counts.view(std::vector<float>(9, 1.0f)), kFloat, "VEC3", 3);
  counts.doc["nodes"][0]["extensions"]["EXT_mesh_gpu_instancing"]["attributes"] = {
      {"TRANSLATION", two}, {"SCALE", three}};
  expectError(counts, "instancing_counts", at + ".attributes.SCALE",
              "count differs from the other attributes' (2)");

  Builder infinite = instanced(Json::object());
  const float inf = std::numeric_limits<float>::infinity();
  const int scales =
      infinite.accessor(infinite.view(std::vector<float>{1, 1, 1, inf, 1, 1}), kFloat, "VEC3", 2);
  infinite.doc["nodes"][0]["extensions"]["EXT_mesh_gpu_instancing"]["attributes"] = {
      {"SCALE", scales}};
  expectError(infinite, "instancing_inf", at + ".attributes.SCALE", "non-finite value");

  Builder zero = instanced(Json::object());
  const int rotations =
      zero.accessor(zero.view(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 0}), kFloat, "VEC4", 2);
  zero.doc["nodes"][0]["extensions"]["EXT_mesh_gpu_instancing"]["attributes"] = {
      {"ROTATION", rotations}};
  expectError(zero, "instancing_zero_rotation", at + ".attributes.ROTATION",
              "zero quaternion at 1");

  // 10^6 + 1 translations without a bufferView: zeros, refused by the accessor's count before
  // any is decoded or placed.
  Builder many = instanced(Json::object());
  const int lots = many.accessor(-1, kFloat, "VEC3", 1'000'001);
  many.doc["nodes"][0]["extensions"]["EXT_mesh_gpu_instancing"]["attributes"] = {
      {"TRANSLATION", lots}};
  expectError(many, "instancing_many", at, "1000001 mesh placements, over the budget of 1000000");
}

TEST(GltfErrors, GpuInstanceScalesPlaceEachCopy) {
  Builder b = instanced(Json::object());
  const int scales = b.accessor(b.view(std::vector<float>{1, 1, 1, 2, 3, 4}), kFloat, "VEC3", 2);
  b.doc["nodes"][0]["extensions"]["EXT_mesh_gpu_instancing"]["attributes"] = {{"SCALE", scales}};
  b.doc["nodes"][0]["translation"] = {0, 0, -1};  // the node's world comes first
  const Scene s = load(b, "instancing_scale");
  ASSERT_EQ(s.instances.size(), 2u);
  EXPECT_EQ(s.instanceTransform(0).pointToWorld({1, 1, 1}), glm::dvec3(1, 1, 0));
  EXPECT_EQ(s.instanceTransform(1).pointToWorld({1, 1, 1}), glm::dvec3(2, 3, 3));
}

// ---- lights ----

// A triangle, and node 1 placing light 0 of `lights` with `node` merged in.
Builder lit(const Json& lights, const Json& node = Json::object()) {
  Builder b = triangle();
  b.doc["extensionsUsed"] = {"KHR_lights_punctual"};
  b.doc["extensions"]["KHR_lights_punctual"]["lights"] = lights;
  Json n = node;
  n["extensions"]["KHR_lights_punctual"]["light"] = 0;
  b.doc["nodes"].push_back(n);
  b.doc["scenes"][0]["nodes"].push_back(1);
  return b;
}

TEST(GltfErrors, BrokenLights) {
  const std::string light = "KHR_lights_punctual.lights[0]";
  Builder type = lit(Json::array({{{"type", "area"}}}));
  expectError(type, "light_type", light + ".type", "unknown type \"area\"");
  Builder range = lit(Json::array({{{"type", "point"}, {"range", -1}}}));
  expectError(range, "light_range", light + ".range", "must be a positive number");
  Builder cone = lit(Json::array(
      {{{"type", "spot"}, {"spot", {{"innerConeAngle", 0.5}, {"outerConeAngle", 0.4}}}}}));
  expectError(cone, "light_cone", light + ".spot",
              "cone angles must satisfy 0 <= innerConeAngle < outerConeAngle <= π/2");
  Builder flat = lit(Json::array({{{"type", "directional"}}}), {{"scale", {1, 1, 0}}});
  expectError(flat, "light_flat", "nodes[1]", "degenerate transform for a directional light");

  const std::string ref = "nodes[1].extensions.KHR_lights_punctual.light";
  Builder missing = lit(Json::array({{{"type", "point"}}}));
  missing.doc["nodes"][1]["extensions"]["KHR_lights_punctual"]["light"] = 4;
  expectError(missing, "light_missing", ref, "light 4 does not exist");
  Builder named = lit(Json::array({{{"type", "point"}}}));
  named.doc["nodes"][1]["extensions"]["KHR_lights_punctual"]["light"] = "sun";
  expectError(named, "light_named", ref, "must be an integer");
}

TEST(GltfErrors, SpotLightConeAndANegativeIntensityReadAsOne) {
  // A spot light at (0, 2, 0), pointing down (−z turned by a quarter turn about +x), cones in
  // radians; intensity −3 is not a number the spec allows: read as the default 1.
  const double s = std::sqrt(0.5);
  Builder b = lit(Json::array({{{"type", "spot"},
                                {"intensity", -3.0},
                                {"spot", {{"innerConeAngle", 0.25}, {"outerConeAngle", 0.5}}}}}),
                  {{"translation", {0, 2, 0}}, {"rotation", {-s, 0, 0, s}}});
  const Scene scene = load(b, "spot");
  ASSERT_EQ(scene.lights.size(), 1u);
  const auto* spot = std::get_if<SpotLight>(&scene.lights[0]);
  ASSERT_NE(spot, nullptr);
  EXPECT_EQ(spot->point.position, glm::vec3(0, 2, 0));
  EXPECT_NEAR(spot->direction.y, -1.0f, 1e-7f);  // the quarter turn in double, rounded to float
  EXPECT_FLOAT_EQ(spot->cosInner, float(std::cos(0.25)));
  EXPECT_FLOAT_EQ(spot->cosOuter, float(std::cos(0.5)));
  EXPECT_FLOAT_EQ(spot->point.intensity.x, 1.0f / std::numbers::pi_v<float>);  // 1 × the 1/π scale
}

TEST(GltfErrors, LightExtensionsWithoutALightAreIgnored) {
  Builder b = lit(Json::array({{{"type", "point"}}}));
  b.doc["nodes"][1]["extensions"]["KHR_lights_punctual"] = {{"note", 1}};
  const Scene s = load(b, "no_light_ref");
  ASSERT_EQ(s.lights.size(), 1u);  // the headlight, since the file places none
  EXPECT_EQ(std::get<PointLight>(s.lights[0]).position, s.camera.from);
}

// ---- cameras ----

// A triangle, and node 1 placing camera 0 (`camera`) with `node` merged in.
Builder filmed(const Json& camera, const Json& node = {{"translation", {0, 0, 5}}}) {
  Builder b = triangle();
  b.doc["cameras"] = Json::array({camera});
  Json n = node;
  n["camera"] = 0;
  b.doc["nodes"].push_back(n);
  b.doc["scenes"][0]["nodes"].push_back(1);
  return b;
}

TEST(GltfErrors, BrokenCameras) {
  const Json perspective = {{"type", "perspective"},
                            {"perspective", {{"yfov", 0.7}, {"znear", 0.1}}}};
  Builder flat = filmed(perspective, {{"scale", {1, 0, 1}}});
  expectError(flat, "camera_flat", "nodes[1]", "degenerate transform for a camera");
  Builder fov = filmed({{"type", "perspective"}, {"perspective", {{"yfov", 3.5}, {"znear", 0.1}}}});
  expectError(fov, "camera_fov", "cameras[0].perspective.yfov", "must be in (0, π)");
  Builder xmag = filmed({{"type", "orthographic"},
                         {"orthographic", {{"xmag", 0}, {"ymag", 1}, {"znear", 0}, {"zfar", 10}}}});
  expectError(xmag, "camera_xmag", "cameras[0].orthographic.xmag", "must be a non-zero number");
  Builder ymag = filmed({{"type", "orthographic"},
                         {"orthographic", {{"xmag", 1}, {"ymag", 0}, {"znear", 0}, {"zfar", 10}}}});
  expectError(ymag, "camera_ymag", "cameras[0].orthographic.ymag", "must be a non-zero number");
  Builder missing = filmed(perspective);
  missing.doc["nodes"][1]["camera"] = 3;
  expectError(missing, "camera_missing", "nodes[1].camera", "camera 3 does not exist");
}

TEST(GltfErrors, OrthographicCameraSpansTwiceItsMagnifications) {
  Builder b = filmed({{"type", "orthographic"},
                      {"orthographic", {{"xmag", 2}, {"ymag", -0.5}, {"znear", 0}, {"zfar", 10}}}});
  const Scene s = load(b, "ortho");
  EXPECT_EQ(s.camera.projection, Projection::Orthographic);
  EXPECT_EQ(s.camera.orthoHeight, 1.0f);  // 2 |ymag|
  EXPECT_EQ(s.image.width, 640);
  EXPECT_EQ(s.image.height, 160);  // 640 |ymag / xmag|
  EXPECT_EQ(s.camera.from, glm::vec3(0, 0, 5));
  EXPECT_EQ(s.camera.to, glm::vec3(0, 0, 4));
}

// ---- materials and textures ----

// A triangle with TEXCOORD_0 using material 0 = `material`, one texture of image 0 (a data URI
// that is a valid PNG signature and nothing more: never decoded unless the material is used).
Builder textured(const Json& material, const Json& texture = {{"source", 0}}) {
  Builder b;
  const int pos = b.positions(kTriangle);
  const int uv = b.accessor(b.view(std::vector<float>{0, 0, 1, 0, 0, 1}), kFloat, "VEC2", 3);
  b.doc["materials"] = Json::array({material});
  b.doc["textures"] = Json::array({texture});
  b.doc["images"] =
      Json::array({{{"uri", "data:image/png;base64," + base64("\x89PNG\r\n\x1a\n....")}}});
  b.single({{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv}}}, {"material", 0}});
  return b;
}

Json baseColor(const Json& info) {
  return {{"pbrMetallicRoughness", {{"baseColorTexture", info}}}};
}

TEST(GltfErrors, BrokenTextureReferences) {
  const std::string info = "materials[0].pbrMetallicRoughness.baseColorTexture";
  Builder texture = textured(baseColor({{"index", 5}}));
  expectError(texture, "texture_missing", info + ".index", "texture 5 does not exist (1 textures)");
  Builder image = textured(baseColor({{"index", 0}}), {{"source", 3}});
  expectError(image, "image_missing", "textures[0].source", "image 3 does not exist (1 images)");
  Builder sampler = textured(baseColor({{"index", 0}}), {{"source", 0}, {"sampler", 2}});
  expectError(sampler, "sampler_missing", "textures[0].sampler", "sampler 2 does not exist");
  Builder wrap = textured(baseColor({{"index", 0}}), {{"source", 0}, {"sampler", 0}});
  wrap.doc["samplers"] = Json::array({{{"wrapS", 10497}, {"wrapT", 1234}}});
  expectError(wrap, "wrap_mode", "samplers[0].wrapT", "unknown wrap mode 1234");
  Builder set = textured(baseColor({{"index", 0}, {"texCoord", 2}}));
  expectError(set, "texcoord_set", info + ".texCoord", "only TEXCOORD_0 and _1 are supported");
}

TEST(GltfErrors, BrokenTextureTransforms) {
  const std::string ext =
      "materials[0].pbrMetallicRoughness.baseColorTexture.extensions.KHR_texture_transform";
  const auto transformed = [](const Json& transform) {
    Builder b =
        textured(baseColor({{"index", 0}, {"extensions", {{"KHR_texture_transform", transform}}}}));
    b.doc["extensionsUsed"] = {"KHR_texture_transform"};
    return b;
  };
  Builder rotation = transformed({{"rotation", "quarter"}});
  expectError(rotation, "transform_rotation", ext + ".rotation", "must be a number");
  Builder offset = transformed({{"offset", {1, 2, 3}}});
  expectError(offset, "transform_offset", ext + ".offset", "must be an array of 2 numbers");
  Builder scale = transformed({{"scale", {1, "x"}}});
  expectError(scale, "transform_scale", ext + ".scale", "must be an array of 2 numbers");
  Builder set = transformed({{"texCoord", 3}});
  expectError(set, "transform_texcoord", ext + ".texCoord", "only TEXCOORD_0 and _1 are supported");
}

TEST(GltfErrors, BrokenAlphaModes) {
  Builder cutoff = triangle();
  cutoff.doc["materials"] = Json::array({{{"alphaMode", "MASK"}, {"alphaCutoff", -0.5}}});
  cutoff.doc["meshes"][0]["primitives"][0]["material"] = 0;
  expectError(cutoff, "alpha_cutoff", "materials[0].alphaCutoff", "must be a non-negative number");
  Builder mode = triangle();
  mode.doc["materials"] = Json::array({{{"alphaMode", "FANCY"}}});
  mode.doc["meshes"][0]["primitives"][0]["material"] = 0;
  expectError(mode, "alpha_mode", "materials[0].alphaMode", "unknown mode \"FANCY\"");
}

TEST(GltfErrors, OutOfRangeMaterialFactorsFallBackToTheirDefaults) {
  // ior 0.8 (< 1, which the extension does not define) and a transmission factor that is a
  // string: each reads as glTF's default (metallic 0 keeps the base colour diffuse).
  Builder b = triangle();
  b.doc["extensionsUsed"] = {"KHR_materials_ior", "KHR_materials_transmission"};
  b.doc["materials"] =
      Json::array({{{"pbrMetallicRoughness", {{"metallicFactor", 0.0}}},
                    {"extensions",
                     {{"KHR_materials_ior", {{"ior", 0.8}}},
                      {"KHR_materials_transmission", {{"transmissionFactor", "all"}}}}}}});
  b.doc["meshes"][0]["primitives"][0]["material"] = 0;
  const Scene s = load(b, "material_defaults");
  ASSERT_EQ(s.materials.size(), 2u);
  const Material& m = s.materials[1];
  EXPECT_EQ(m.ior, 1.5f);
  EXPECT_EQ(m.transmit, Color(0.0f));
  EXPECT_EQ(m.alpha, 1.0f);
  EXPECT_EQ(m.diffuse, Color(1.0f));
}

TEST(GltfErrors, TexturesOfUnusedMaterialsAreNeverDecoded) {
  // Material 0 (unused) names an image that cannot decode, material 1 (used) has no texture: the
  // file loads, and the unused material's texture is dropped. Used, the same image is an error.
  Builder b = textured(baseColor({{"index", 0}}));
  b.doc["materials"].push_back({{"pbrMetallicRoughness", {{"metallicFactor", 0.0}}}});
  b.doc["meshes"][0]["primitives"][0]["material"] = 1;
  const Scene s = load(b, "unused_texture");
  ASSERT_EQ(s.materials.size(), 3u);
  EXPECT_FALSE(s.materials[1].diffuseTexture.valid());
  EXPECT_TRUE(s.images.empty());
  b.doc["meshes"][0]["primitives"][0]["material"] = 0;
  EXPECT_CONTAINS(loadError(b, "used_texture"), "used_texture.gltf: images[0]: cannot decode: ");
}

TEST(GltfErrors, AnImageWithoutBytesIsAnError) {
  Builder b = textured(baseColor({{"index", 0}}));
  b.view(std::vector<uint8_t>{});  // an empty view
  b.doc["images"] = Json::array(
      {{{"bufferView", int(b.doc["bufferViews"].size()) - 1}, {"mimeType", "image/png"}}});
  // glTF requires byteLength >= 1: refused where tinygltf would read it
  expectError(b, "empty_image", "bufferViews[2].byteLength", "0 must be an integer of at least 1");
}

// ---- numbers tinygltf would misread ----

TEST(GltfErrors, NegativeOrZeroSizesAndOffsetsAreLocated) {
  // tinygltf read a negative byteOffset as 0 (the file loaded) and named no place for the rest
  const struct {
    const char* name;
    std::vector<const char*> at;  // JSON keys down to the value
    int value;
    const char* path;
    const char* reason;
  } cases[] = {
      {"accessor_offset",
       {"accessors", "0", "byteOffset"},
       -4,
       "accessors[0].byteOffset",
       "-4 must be an integer of at least 0"},
      {"accessor_count",
       {"accessors", "0", "count"},
       -3,
       "accessors[0].count",
       "-3 must be an integer of at least 1"},
      {"view_offset",
       {"bufferViews", "0", "byteOffset"},
       -4,
       "bufferViews[0].byteOffset",
       "-4 must be an integer of at least 0"},
      {"view_length",
       {"bufferViews", "0", "byteLength"},
       -36,
       "bufferViews[0].byteLength",
       "-36 must be an integer of at least 1"},
      {"view_stride",
       {"bufferViews", "0", "byteStride"},
       -12,
       "bufferViews[0].byteStride",
       "-12 must be an integer of at least 0"},
  };
  for (const auto& k : cases) {
    Builder b = triangle();
    b.doc[k.at[0]][std::stoi(k.at[1])][k.at[2]] = k.value;
    expectError(b, k.name, k.path, k.reason);
  }
}

TEST(GltfErrors, NumbersBeyondWhatTheyAreReadAsAreLocated) {
  Builder overflow = triangle();
  overflow.doc["accessors"][0]["max"] = {1234567, 1, 0};
  overflow.replace = {"1234567", "1e999"};
  expectError(overflow, "overflow", "accessors[0].max[0]", "number 1e999 overflows a double");
  Builder length = triangle();
  length.doc["bufferViews"][0]["byteLength"] = uint64_t(1) << 62;
  expectError(length, "view_length_2p62", "bufferViews[0]",
              "bytes [0, +4611686018427387904) run past the end of buffer 0");
  // an int in tinygltf: 2^40 would wrap to bufferView 0 and load
  Builder view = triangle();
  view.doc["accessors"][0]["bufferView"] = uint64_t(1) << 40;
  expectError(view, "view_index_2p40", "accessors[0].bufferView",
              "1099511627776 does not fit the 32-bit integer it is read as");
  // 2^63 and more do not convert to int64: shown as the double they are
  Builder huge = triangle();
  huge.doc["bufferViews"][0]["buffer"] = uint64_t(1) << 63;
  expectError(huge, "view_buffer_2p63", "bufferViews[0].buffer",
              "9223372036854775808.000000 does not fit the 32-bit integer it is read as");
  // extras are the file's own: not checked
  Builder extras = triangle();
  extras.doc["accessors"][0]["extras"] = {{"bufferView", uint64_t(1) << 40}, {"count", -1}};
  EXPECT_EQ(loadError(extras, "extras"), "(no error)");
}

// ---- the decoding budget ----

TEST(GltfErrors, SharedAccessorsAreDecodedOnceAgainstTheBudget) {
  // Eight primitives of one mesh read one accessor of 6 vertices (2 triangles): the budget holds
  // 8 built meshes (6 · 12 + 2 · 12 bytes each), the positions decoded once (6 · 24, doubles) and
  // one triangle list (2 · 12). Decoded per primitive, it would need 7 · 168 bytes more.
  Builder b;
  const int pos = b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 0, 1, 1});
  Json primitives = Json::array();
  for (int i = 0; i < 8; ++i) primitives.push_back({{"attributes", {{"POSITION", pos}}}});
  b.single(primitives[0]);
  b.doc["meshes"][0]["primitives"] = primitives;
  const size_t need = 8 * (6 * 12 + 2 * 12) + 6 * 24 + 2 * 12;
  GltfLoadOptions exact;
  exact.maxDecodedBytes = need;
  std::vector<std::string> warnings;
  EXPECT_EQ(rt::test::load(b, "budget_exact", &warnings, exact).triangleCount(), 16u);
  // The meshes are reserved first (768 bytes), then the positions decoded (144), then the
  // triangle list (24): one byte less and the last is refused; 25 less, the positions.
  GltfLoadOptions under;
  under.maxDecodedBytes = need - 1;
  expectError(b, "budget_triangles", "meshes[0].primitives[0]",
              "decoding 24 more bytes would pass the budget of 935 bytes a file may decode and "
              "build (912 so far)",
              under);
  under.maxDecodedBytes = need - 25;
  expectError(b, "budget_positions", "accessors[0]",
              "decoding 144 more bytes would pass the budget of 911 bytes a file may decode and "
              "build (768 so far)",
              under);
}

// ---- primitives ----

TEST(GltfErrors, BrokenPrimitives) {
  Builder mode = triangle();
  mode.doc["meshes"][0]["primitives"][0]["mode"] = 9;
  expectError(mode, "primitive_mode", "meshes[0].primitives[0].mode", "unknown mode 9");
  Builder material = triangle();
  material.doc["meshes"][0]["primitives"][0]["material"] = 4;
  expectError(material, "primitive_material", "meshes[0].primitives[0].material",
              "material 4 does not exist");
}

TEST(GltfErrors, MeshesWithNoValidTriangleAreSkipped) {
  // A triangle whose vertices are all infinite, placed once (baked) and, in a second file, by two
  // nodes (instanced): neither leaves a mesh or an instance, nor a box to centre the scene on.
  const float inf = std::numeric_limits<float>::infinity();
  for (const int placements : {1, 2}) {
    SCOPED_TRACE(placements);
    Builder b;
    b.single({{"attributes", {{"POSITION", b.positions({inf, 0, 0, inf, 1, 0, inf, 0, 1})}}}});
    if (placements == 2) {
      b.doc["nodes"].push_back({{"mesh", 0}, {"translation", {0, 1, 0}}});
      b.doc["scenes"][0]["nodes"].push_back(1);
    }
    std::vector<std::string> warnings;
    const Scene s = load(b, "unusable", &warnings);
    EXPECT_TRUE(s.meshes.empty());
    EXPECT_TRUE(s.instances.empty());
    EXPECT_EQ(s.origin, glm::dvec3(0.0));
    // The default framing of nothing: looking at the origin from the front.
    EXPECT_EQ(s.camera.to, glm::vec3(0.0f));
    EXPECT_GT(s.camera.from.z, 0.0f);
    EXPECT_EQ(warningsWith(warnings, "non-finite or beyond 1.8e18"), 1u);
  }
}

// ---- files ----

TEST(GltfErrors, AnEmptyFileIsAnError) {
  const fs::path file =
      fs::temp_directory_path() / ("rt_gltf_errors_" + std::to_string(::getpid()) + "_empty.gltf");
  std::ofstream{file};
  std::vector<std::string> warnings;
  std::string error = "(no error)";
  try {
    loadGltf(file, warnings);
  } catch (const InputError& e) {
    error = e.what();
  }
  fs::remove(file);
  EXPECT_EQ(error, file.string() + ": empty file");
}

TEST(GltfErrors, AnEmptyExternalBufferIsNamedByItsUri) {
  const fs::path dir = fs::temp_directory_path() /
                       ("rt_gltf_errors_" + std::to_string(::getpid()) + "_empty_buffer");
  fs::create_directories(dir);
  std::ofstream{dir / "empty.bin"};
  Json doc = {{"asset", {{"version", "2.0"}}},
              {"buffers", {{{"byteLength", 36}, {"uri", "empty.bin"}}}},
              {"bufferViews", {{{"buffer", 0}, {"byteLength", 36}}}},
              {"accessors",
               {{{"bufferView", 0}, {"componentType", kFloat}, {"type", "VEC3"}, {"count", 3}}}},
              {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}}}}}}},
              {"nodes", {{{"mesh", 0}}}}};
  std::ofstream(dir / "model.gltf") << doc.dump();
  std::vector<std::string> warnings;
  std::string error = "(no error)";
  try {
    loadGltf(dir / "model.gltf", warnings);
  } catch (const InputError& e) {
    error = e.what();
  }
  fs::remove_all(dir);
  EXPECT_CONTAINS(error, "model.gltf: buffers[0].uri \"empty.bin\": empty file ");
}

}  // namespace
