// glTF accessors decoded per the spec for every component type each attribute permits (positions,
// normals, colours, texture coordinates, instance rotations, indices), sparse and unbacked ones,
// and each broken accessor refused with the file and the glTF path named.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "gltf_builder.h"
#include "scene.h"

namespace {

using namespace rt;
using namespace rt::test;

inline constexpr int kShort = 5122;

#define EXPECT_CONTAINS(haystack, needle)                          \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) \
      << "expected to find: " << (needle) << "\n                in: " << (haystack)

const std::vector<float> kTriangle = {0, 0, 0, 1, 0, 0, 0, 1, 0};

// The spec's decoding of normalised integers (glTF 2.0, "Animations" and KHR_mesh_quantization):
// unsigned c / (2^b − 1), signed max(c / (2^(b−1) − 1), −1).
double unorm8(int c) { return c / 255.0; }
double unorm16(int c) { return c / 65535.0; }
double snorm8(int c) { return std::max(c / 127.0, -1.0); }
double snorm16(int c) { return std::max(c / 32767.0, -1.0); }

// Every file here marks quantized attributes as the spec asks.
Builder quantized() {
  Builder b;
  b.doc["extensionsUsed"] = {"KHR_mesh_quantization"};
  b.doc["extensionsRequired"] = {"KHR_mesh_quantization"};
  return b;
}

// The error loading b gives, which must name the file, then `path`, then `reason`.
void expectError(Builder& b, const std::string& name, const std::string& path,
                 const std::string& reason) {
  EXPECT_CONTAINS(loadError(b, name), name + ".gltf: " + path + ": " + reason);
}

// ---- positions ----

TEST(GltfAccessors, UnsignedBytePositionsAreValuesOrNormalised) {
  for (const bool normalized : {false, true}) {
    SCOPED_TRACE(normalized);
    Builder b = quantized();
    // Three vertices, each padded to 4 bytes (attributes are 4-byte aligned). Unnormalised, the
    // values stay below 64, where a scene without a camera is not re-centred.
    const uint8_t big = normalized ? 255 : 60;
    const std::vector<uint8_t> raw = {0, 0, 0, 0, 40, 0, 3, 0, big, 17, 0, 0};
    b.single({{"attributes",
               {{"POSITION", b.accessor(b.view(raw, 4), kUByte, "VEC3", 3, normalized)}}}});
    const Scene s = load(b, "ubyte_positions");
    ASSERT_EQ(s.meshes.size(), 1u);
    const auto& p = s.meshes[0].positions;
    ASSERT_EQ(p.size(), 3u);
    const auto value = [&](int c) { return float(normalized ? unorm8(c) : c); };
    EXPECT_EQ(p[1], glm::vec3(value(40), 0, value(3)));
    EXPECT_EQ(p[2], glm::vec3(value(big), value(17), 0));
  }
}

TEST(GltfAccessors, ShortPositionsAreValuesOrNormalised) {
  for (const bool normalized : {false, true}) {
    SCOPED_TRACE(normalized);
    Builder b = quantized();
    const std::vector<int16_t> raw = {0, 0, 0, 0, -32768, 30, 5, 0, 32767, -40, 0, 0};
    b.single({{"attributes",
               {{"POSITION", b.accessor(b.view(raw, 8), kShort, "VEC3", 3, normalized)}}}});
    const Scene s = load(b, "short_positions");
    ASSERT_EQ(s.meshes.size(), 1u);
    const auto& p = s.meshes[0].positions;
    const auto value = [&](int c) { return float(normalized ? snorm16(c) : c); };
    // The triangles' box is centred near the origin, so nothing is re-centred: exact values.
    // −32768 clamps to −1
    EXPECT_EQ(p[1], glm::vec3(normalized ? -1.0f : -32768.0f, value(30), value(5)));
    EXPECT_EQ(p[2], glm::vec3(value(32767), value(-40), 0));
  }
}

TEST(GltfAccessors, SignedByteAndUnsignedShortPositionsUnnormalised) {
  Builder b = quantized();
  const std::vector<int8_t> bytes = {0, 0, 0, 0, -7, 2, 0, 0, 0, 9, 1, 0};
  b.single({{"attributes", {{"POSITION", b.accessor(b.view(bytes, 4), kByte, "VEC3", 3)}}}});
  const Scene s = load(b, "byte_positions");
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.meshes[0].positions[1], glm::vec3(-7, 2, 0));
  EXPECT_EQ(s.meshes[0].positions[2], glm::vec3(0, 9, 1));

  Builder u = quantized();
  const std::vector<uint16_t> shorts = {0, 0, 0, 0, 50, 2, 0, 0, 0, 9, 60, 0};
  u.single({{"attributes", {{"POSITION", u.accessor(u.view(shorts, 8), kUShort, "VEC3", 3)}}}});
  const Scene t = load(u, "ushort_positions");
  ASSERT_EQ(t.meshes.size(), 1u);
  EXPECT_EQ(t.meshes[0].positions[1], glm::vec3(50, 2, 0));
  EXPECT_EQ(t.meshes[0].positions[2], glm::vec3(0, 9, 60));
}

// ---- normals ----

TEST(GltfAccessors, ByteAndShortNormalsAreNormalisedThenMadeUnit) {
  for (const int type : {kByte, kShort}) {
    SCOPED_TRACE(type);
    Builder b = quantized();
    const int pos = b.positions(kTriangle);
    int normals = -1;
    if (type == kByte)
      normals =
          b.accessor(b.view(std::vector<int8_t>{0, 0, 127, 0, 0, 90, 90, 0, -128, 0, 0, 0}, 4),
                     kByte, "VEC3", 3, true);
    else
      normals = b.accessor(
          b.view(std::vector<int16_t>{0, 0, 32767, 0, 0, 300, 400, 0, -32768, 0, 0, 0}, 8), kShort,
          "VEC3", 3, true);
    b.single({{"attributes", {{"POSITION", pos}, {"NORMAL", normals}}}});
    const Scene s = load(b, "quantized_normals");
    ASSERT_EQ(s.meshes.size(), 1u);
    const auto& n = s.meshes[0].normals;
    ASSERT_EQ(n.size(), 3u);
    // Decoded, then normalised by the loader (in double, rounded once): within 2 float ULPs of 1.
    const glm::dvec3 second = type == kByte ? glm::dvec3(0, snorm8(90), snorm8(90))
                                            : glm::dvec3(0, snorm16(300), snorm16(400));
    const glm::dvec3 unit = glm::normalize(second);
    EXPECT_EQ(n[0], glm::vec3(0, 0, 1));
    EXPECT_NEAR(n[1].y, unit.y, 2.4e-7);
    EXPECT_NEAR(n[1].z, unit.z, 2.4e-7);
    EXPECT_EQ(n[2], glm::vec3(-1, 0, 0));  // the most negative integer clamps to −1
  }
}

TEST(GltfAccessors, NormalCountMustMatchThePositions) {
  Builder b;
  const int normals = b.accessor(b.view(std::vector<float>{0, 0, 1, 0, 0, 1}), kFloat, "VEC3", 2);
  b.single({{"attributes", {{"POSITION", b.positions(kTriangle)}, {"NORMAL", normals}}}});
  expectError(b, "normal_count", "meshes[0].primitives[0].attributes.NORMAL",
              "count differs from POSITION's (3)");
}

// ---- colours ----

TEST(GltfAccessors, UnsignedByteAndShortColoursAreNormalised) {
  Builder b;
  const int pos = b.positions(kTriangle);
  // RGBA bytes (alpha ignored), then RGB shorts padded to 8 bytes.
  const int rgba =
      b.accessor(b.view(std::vector<uint8_t>{255, 0, 51, 7, 0, 128, 0, 255, 1, 2, 3, 4}), kUByte,
                 "VEC4", 3, true);
  const int rgb =
      b.accessor(b.view(std::vector<uint16_t>{65535, 0, 13107, 0, 0, 32768, 0, 0, 1, 2, 3, 0}, 8),
                 kUShort, "VEC3", 3, true);
  b.single({{"attributes", {{"POSITION", pos}, {"COLOR_0", rgba}}}});
  b.doc["meshes"][0]["primitives"].push_back(
      {{"attributes", {{"POSITION", pos}, {"COLOR_0", rgb}}}});
  const Scene s = load(b, "colours");
  ASSERT_EQ(s.meshes.size(), 2u);
  const auto& c8 = s.meshes[0].colors;
  const auto& c16 = s.meshes[1].colors;
  ASSERT_EQ(c8.size(), 3u);
  ASSERT_EQ(c16.size(), 3u);
  EXPECT_EQ(c8[0], Color(1, 0, float(unorm8(51))));
  EXPECT_EQ(c8[1], Color(0, float(unorm8(128)), 0));
  EXPECT_EQ(c8[2], Color(float(unorm8(1)), float(unorm8(2)), float(unorm8(3))));
  EXPECT_EQ(c16[0], Color(1, 0, float(unorm16(13107))));
  EXPECT_EQ(c16[1], Color(0, float(unorm16(32768)), 0));
}

TEST(GltfAccessors, NegativeColoursAreDroppedWithAWarning) {
  Builder b;
  const int colours =
      b.accessor(b.view(std::vector<float>{1, 1, 1, 0.5f, -0.25f, 0, 1, 1, 1}), kFloat, "VEC3", 3);
  b.single({{"attributes", {{"POSITION", b.positions(kTriangle)}, {"COLOR_0", colours}}}});
  std::vector<std::string> warnings;
  const Scene s = load(b, "negative_colours", &warnings);
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_TRUE(s.meshes[0].colors.empty());
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_CONTAINS(warnings[0],
                  "negative_colours.gltf: meshes[0].primitives[0].attributes.COLOR_0: negative or "
                  "non-finite colours; COLOR_0 ignored");
}

// ---- texture coordinates ----

TEST(GltfAccessors, TextureCoordinatesInEveryQuantizedType) {
  Builder b = quantized();
  const int pos = b.positions(kTriangle);
  // Each VEC2 set padded to 4-byte elements: bytes (2 + 2 padding), shorts exactly 4.
  const int ub =
      b.accessor(b.view(std::vector<uint8_t>{0, 255, 0, 0, 51, 102, 0, 0, 255, 0, 0, 0}, 4), kUByte,
                 "VEC2", 3, true);
  const int sb =
      b.accessor(b.view(std::vector<int8_t>{-128, 127, 0, 0, 64, -64, 0, 0, 1, -1, 0, 0}, 4), kByte,
                 "VEC2", 3, true);
  const int us = b.accessor(b.view(std::vector<uint16_t>{0, 65535, 32768, 1, 65535, 0}), kUShort,
                            "VEC2", 3, true);
  const int ss = b.accessor(b.view(std::vector<int16_t>{-3, 4, 7, -8, 0, 2}), kShort, "VEC2", 3);
  Json primitives = Json::array();
  for (const int uv : {ub, sb, us, ss})
    primitives.push_back({{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv}}}});
  b.single(primitives[0]);
  b.doc["meshes"][0]["primitives"] = primitives;
  const Scene s = load(b, "texcoords");
  ASSERT_EQ(s.meshes.size(), 4u);
  for (const auto& m : s.meshes) ASSERT_EQ(m.texcoords[0].size(), 3u);
  const auto& t = s.meshes;
  EXPECT_EQ(t[0].texcoords[0][0], glm::vec2(0, 1));
  EXPECT_EQ(t[0].texcoords[0][1], glm::vec2(float(unorm8(51)), float(unorm8(102))));
  EXPECT_EQ(t[1].texcoords[0][0], glm::vec2(-1, 1));
  EXPECT_EQ(t[1].texcoords[0][1], glm::vec2(float(snorm8(64)), float(snorm8(-64))));
  EXPECT_EQ(t[2].texcoords[0][1], glm::vec2(float(unorm16(32768)), float(unorm16(1))));
  EXPECT_EQ(t[3].texcoords[0][0], glm::vec2(-3, 4));
  EXPECT_EQ(t[3].texcoords[0][1], glm::vec2(7, -8));
}

TEST(GltfAccessors, NonFiniteTextureCoordinatesBecomeZeroWithAWarning) {
  const float inf = std::numeric_limits<float>::infinity();
  Builder b;
  const int uv =
      b.accessor(b.view(std::vector<float>{0.25f, 0.5f, inf, 1, 2e30f, 0.75f}), kFloat, "VEC2", 3);
  b.single({{"attributes", {{"POSITION", b.positions(kTriangle)}, {"TEXCOORD_1", uv}}}});
  std::vector<std::string> warnings;
  const Scene s = load(b, "bad_uv", &warnings);
  ASSERT_EQ(s.meshes.size(), 1u);
  const auto& t = s.meshes[0].texcoords[1];
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[0], glm::vec2(0.25f, 0.5f));
  EXPECT_EQ(t[1], glm::vec2(0, 1));      // infinity
  EXPECT_EQ(t[2], glm::vec2(0, 0.75f));  // beyond ±1e30
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_CONTAINS(warnings[0],
                  "bad_uv.gltf: meshes[0].primitives[0].attributes.TEXCOORD_1: non-finite texture "
                  "coordinates replaced by 0");
}

// ---- EXT_mesh_gpu_instancing rotations ----

TEST(GltfAccessors, ByteAndShortInstanceRotationsAreNormalisedQuaternions) {
  for (const int type : {kByte, kShort}) {
    SCOPED_TRACE(type);
    Builder b = quantized();
    b.doc["extensionsUsed"].push_back("EXT_mesh_gpu_instancing");
    const int pos = b.positions(kTriangle);
    // Instance 0: a quarter turn about +z (x, y, z, w) = (0, 0, s, s) for any s > 0; instance 1:
    // (0, 0, 0, −1 after clamping), the identity.
    int rotations = -1;
    if (type == kByte)
      rotations = b.accessor(b.view(std::vector<int8_t>{0, 0, 100, 100, 0, 0, 0, -128}), kByte,
                             "VEC4", 2, true);
    else
      rotations = b.accessor(b.view(std::vector<int16_t>{0, 0, 20000, 20000, 0, 0, 0, -32768}),
                             kShort, "VEC4", 2, true);
    b.single({{"attributes", {{"POSITION", pos}}}});
    b.doc["nodes"][0]["extensions"]["EXT_mesh_gpu_instancing"]["attributes"] = {
        {"ROTATION", rotations}};
    const Scene s = load(b, "rotations");
    ASSERT_EQ(s.instances.size(), 2u);
    // The rotation is of the normalised quaternion, in double: (1, 0, 0) goes to (0, 1, 0) within
    // a few double ULPs.
    const glm::dvec3 x = s.instanceTransform(0).pointToWorld({1, 0, 0});
    EXPECT_NEAR(x.x, 0.0, 1e-15);
    EXPECT_NEAR(x.y, 1.0, 1e-15);
    EXPECT_NEAR(x.z, 0.0, 1e-15);
    EXPECT_EQ(s.instanceTransform(1).pointToWorld({1, 2, 3}), glm::dvec3(1, 2, 3));
  }
}

// ---- indices ----

TEST(GltfAccessors, SparseIndicesReplaceTheListedOnes) {
  for (const int indexType : {kUByte, kUInt}) {
    SCOPED_TRACE(indexType);
    Builder b;
    const int pos = b.positions({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0});
    const int base =
        b.accessor(b.view(std::vector<uint16_t>{0, 1, 2, 0, 1, 2}), kUShort, "SCALAR", 6);
    const int which = indexType == kUByte ? b.view(std::vector<uint8_t>{4, 5})
                                          : b.view(std::vector<uint32_t>{4, 5});
    const int values = b.view(std::vector<uint16_t>{2, 3});
    b.doc["accessors"][size_t(base)]["sparse"] = {
        {"count", 2},
        {"indices", {{"bufferView", which}, {"componentType", indexType}}},
        {"values", {{"bufferView", values}}}};
    b.single({{"attributes", {{"POSITION", pos}}}, {"indices", base}});
    const Scene s = load(b, "sparse_indices");
    ASSERT_EQ(s.meshes.size(), 1u);
    ASSERT_EQ(s.meshes[0].triangles.size(), 2u);
    EXPECT_EQ(s.meshes[0].triangles[0], glm::uvec3(0, 1, 2));
    EXPECT_EQ(s.meshes[0].triangles[1], glm::uvec3(0, 2, 3));
  }
}

TEST(GltfAccessors, UnbackedPositionsAreZerosUnderTheirSparseValues) {
  // No bufferView: four zero positions, three of them then written by the sparse values.
  Builder b;
  const int pos = b.accessor(-1, kFloat, "VEC3", 4);
  b.doc["accessors"][size_t(pos)]["sparse"] = {
      {"count", 3},
      {"indices",
       {{"bufferView", b.view(std::vector<uint8_t>{1, 2, 3})}, {"componentType", kUByte}}},
      {"values", {{"bufferView", b.view(std::vector<float>{1, 0, 0, 1, 1, 0, 0, 1, 0})}}}};
  const int ind = b.accessor(b.view(std::vector<uint32_t>{0, 1, 2, 0, 2, 3}), kUInt, "SCALAR", 6);
  b.single({{"attributes", {{"POSITION", pos}}}, {"indices", ind}});
  const Scene s = load(b, "unbacked");
  ASSERT_EQ(s.meshes.size(), 1u);
  const auto& m = s.meshes[0];
  ASSERT_EQ(m.positions.size(), 4u);
  EXPECT_EQ(m.positions[0], glm::vec3(0, 0, 0));
  EXPECT_EQ(m.positions[1], glm::vec3(1, 0, 0));
  EXPECT_EQ(m.positions[2], glm::vec3(1, 1, 0));
  EXPECT_EQ(m.positions[3], glm::vec3(0, 1, 0));
  EXPECT_EQ(m.triangles.size(), 2u);
}

TEST(GltfAccessors, IndicesWithoutABufferViewAreRefusedByTheParser) {
  // tinygltf refuses them while parsing (the spec allows them only for attributes), so the
  // index reader never sees one: the message is tinygltf's, naming the accessor.
  Builder b;
  const int pos = b.positions(kTriangle);
  const int ind = b.accessor(-1, kUInt, "SCALAR", 3);
  b.single({{"attributes", {{"POSITION", pos}}}, {"indices", ind}});
  EXPECT_CONTAINS(loadError(b, "unbacked_indices"),
                  "unbacked_indices.gltf: accessor[1] invalid bufferView");
}

TEST(GltfAccessors, SparseTextureCoordinatesOverNormalisedShorts) {
  Builder b = quantized();
  const int pos = b.positions(kTriangle);
  const int uv =
      b.accessor(b.view(std::vector<uint16_t>{0, 0, 65535, 0, 0, 65535}), kUShort, "VEC2", 3, true);
  b.doc["accessors"][size_t(uv)]["sparse"] = {
      {"count", 1},
      {"indices", {{"bufferView", b.view(std::vector<uint16_t>{2})}, {"componentType", kUShort}}},
      {"values", {{"bufferView", b.view(std::vector<uint16_t>{13107, 52428})}}}};
  b.single({{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv}}}});
  const Scene s = load(b, "sparse_uv");
  ASSERT_EQ(s.meshes.size(), 1u);
  const auto& t = s.meshes[0].texcoords[0];
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[1], glm::vec2(1, 0));
  // the sparse value, normalised too
  EXPECT_EQ(t[2], glm::vec2(float(unorm16(13107)), float(unorm16(52428))));
}

TEST(GltfAccessors, SparseValuesOfQuantizedAttributesDecodeAsTheirBase) {
  // Short positions and byte normals, each with one element replaced by a sparse value of its
  // own (normalised) component type.
  Builder b = quantized();
  const int pos = b.accessor(b.view(std::vector<int16_t>{0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0}, 8),
                             kShort, "VEC3", 3);
  b.doc["accessors"][size_t(pos)]["sparse"] = {
      {"count", 1},
      {"indices", {{"bufferView", b.view(std::vector<uint8_t>{1})}, {"componentType", kUByte}}},
      {"values", {{"bufferView", b.view(std::vector<int16_t>{5, -2, 3})}}}};
  const int nor =
      b.accessor(b.view(std::vector<int8_t>{0, 0, 127, 0, 0, 0, 127, 0, 0, 0, 127, 0}, 4), kByte,
                 "VEC3", 3, true);
  b.doc["accessors"][size_t(nor)]["sparse"] = {
      {"count", 1},
      {"indices", {{"bufferView", b.view(std::vector<uint8_t>{2})}, {"componentType", kUByte}}},
      {"values", {{"bufferView", b.view(std::vector<int8_t>{-128, 0, 0})}}}};
  b.single({{"attributes", {{"POSITION", pos}, {"NORMAL", nor}}}});
  const Scene s = load(b, "sparse_quantized");
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.meshes[0].positions[1], glm::vec3(5, -2, 3));
  ASSERT_EQ(s.meshes[0].normals.size(), 3u);
  EXPECT_EQ(s.meshes[0].normals[2], glm::vec3(-1, 0, 0));  // −128 clamps to −1
}

TEST(GltfAccessors, NormalizedIndicesAreAnError) {
  Builder b;
  const int pos = b.positions(kTriangle);
  const int ind = b.accessor(b.view(std::vector<uint8_t>{0, 1, 2, 0}), kUByte, "SCALAR", 3, true);
  b.single({{"attributes", {{"POSITION", pos}}}, {"indices", ind}});
  expectError(b, "normalized_indices", "accessors[1]", "indices must not be normalized");
}

// ---- what each reader permits ----

TEST(GltfAccessors, AnAccessorOfTheWrongKindIsRefusedNamingItsUser) {
  const std::string position = "meshes[0].primitives[0].attributes.POSITION";
  {
    Builder b;
    b.single({{"attributes", {{"POSITION", 7}}}});
    b.positions(kTriangle);
    expectError(b, "missing_accessor", position, "accessor 7 does not exist (1 accessors)");
  }
  {
    Builder b;
    b.single({{"attributes", {{"POSITION", b.accessor(b.view(kTriangle), kFloat, "VEC2", 4)}}}});
    expectError(b, "vec2_positions", "accessors[0]", "type 2 not allowed for " + position);
  }
  {
    Builder b;
    b.single({{"attributes",
               {{"POSITION", b.accessor(b.view(std::vector<uint32_t>(9, 0)), kUInt, "VEC3", 3)}}}});
    expectError(b, "uint_positions", "accessors[0]",
                "componentType 5125 not allowed for " + position);
  }
  {
    Builder b;
    b.single(
        {{"attributes", {{"POSITION", b.accessor(b.view(kTriangle), kFloat, "VEC3", 3, true)}}}});
    expectError(b, "normalized_float", "accessors[0]",
                "normalized is only allowed for 8- and 16-bit components");
  }
  {
    Builder b;
    const int pos = b.positions(kTriangle);
    const int ind = b.accessor(b.view(std::vector<float>{0, 1, 2}), kFloat, "SCALAR", 3);
    b.single({{"attributes", {{"POSITION", pos}}}, {"indices", ind}});
    expectError(b, "float_indices", "accessors[1]",
                "componentType 5126 not allowed for meshes[0].primitives[0].indices");
  }
  {
    Builder b;
    b.positions(kTriangle);
    b.single({{"attributes", {{"NORMAL", 0}}}});
    expectError(b, "no_position", "meshes[0].primitives[0].attributes", "no POSITION");
  }
}

// ---- sparse and view bounds ----

TEST(GltfAccessors, BrokenSparseAccessorsAreRefused) {
  const auto withSparse = [](const Json& sparse) {
    Builder b;
    const int pos = b.positions(kTriangle);
    b.view(std::vector<uint8_t>{0, 9, 0, 0});      // view 1: indices
    b.view(std::vector<float>{1, 2, 3, 4, 5, 6});  // view 2: values
    b.doc["accessors"][size_t(pos)]["sparse"] = sparse;
    b.single({{"attributes", {{"POSITION", pos}}}});
    return b;
  };
  Builder floatIndices = withSparse({{"count", 1},
                                     {"indices", {{"bufferView", 1}, {"componentType", kFloat}}},
                                     {"values", {{"bufferView", 2}}}});
  expectError(floatIndices, "sparse_float_indices", "accessors[0].sparse.indices",
              "componentType 5126 is not an unsigned integer type");
  Builder outOfRange = withSparse({{"count", 2},
                                   {"indices", {{"bufferView", 1}, {"componentType", kUByte}}},
                                   {"values", {{"bufferView", 2}}}});
  expectError(outOfRange, "sparse_index_range", "accessors[0].sparse.indices",
              "index 9 out of range (count 3)");
  Builder noView = withSparse({{"count", 1},
                               {"indices", {{"bufferView", 5}, {"componentType", kUByte}}},
                               {"values", {{"bufferView", 2}}}});
  expectError(noView, "sparse_no_view", "accessors[0].sparse.indices",
              "bufferView 5 does not exist (3 buffer views)");
  Builder shortValues = withSparse({{"count", 1},
                                    {"indices", {{"bufferView", 1}, {"componentType", kUByte}}},
                                    {"values", {{"bufferView", 2}, {"byteOffset", 16}}}});
  expectError(shortValues, "sparse_values_short", "accessors[0].sparse.values",
              "1 elements of 12 bytes, stride 12, from byte 16 run past the end of bufferViews[2] "
              "(24 bytes)");
}

TEST(GltfAccessors, ViewsMustLieInTheirBuffer) {
  {
    Builder b;
    b.single({{"attributes", {{"POSITION", b.positions(kTriangle)}}}});
    b.doc["bufferViews"][0]["buffer"] = 3;
    expectError(b, "view_buffer", "bufferViews[0]", "buffer 3 does not exist");
  }
  {
    Builder b;
    b.single({{"attributes", {{"POSITION", b.positions(kTriangle)}}}});
    b.doc["bufferViews"][0]["byteOffset"] = 8;
    expectError(b, "view_past_buffer", "bufferViews[0]",
                "bytes [8, +36) run past the end of buffer 0 (36 bytes)");
  }
}

}  // namespace
