// glTF buffers whose bytes rt holds itself (gltf_buffer_plan.h): a GLB's BIN chunk where the
// file's bytes lie, each external file once however many buffers name it, data URIs as tinygltf
// decodes them. The same model as a data URI, as an external file and as a GLB must load to the
// same scene, bit for bit; the JSON tinygltf parses is rewritten and the model put back as the
// file wrote it.
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "gltf_buffer_plan.h"
#include "gltf_builder.h"
#include "image_encoders.h"
#include "input_error.h"
#include "model_files.h"
#include "temp_dir.h"

namespace {

namespace fs = std::filesystem;
using namespace rt::test;
using rt::gltf::BufferPlan;
using rt::gltf::percentDecoded;
using rt::gltf::planBuffers;

#define EXPECT_CONTAINS(text, part)                          \
  EXPECT_NE(std::string(text).find(part), std::string::npos) \
      << "expected to find: " << (part) << "\n in: " << (text)

// A textured quad: positions, indices, texture coordinates and a 2×1 PNG, all in views of the
// one buffer, the PNG's image stored in a bufferView.
Builder texturedQuad() {
  Builder b;
  const int pos = b.positions({-1, 1, 0, 1, 1, 0, -1, -1, 0, 1, -1, 0});
  const int ind = b.accessor(b.view(std::vector<uint16_t>{0, 2, 1, 1, 2, 3}), kUShort, "SCALAR", 6);
  const int uv = b.accessor(b.view(std::vector<float>{0, 0, 1, 0, 0, 1, 1, 1}), kFloat, "VEC2", 4);
  PngSpec spec;
  spec.width = 2;
  const Bytes png = encodePng(spec, Bytes{64, 0, 0, 255, 128, 32});
  EXPECT_FALSE(png.empty());
  b.doc["images"] = Json::array({{{"bufferView", b.view(png)}, {"mimeType", "image/png"}}});
  b.doc["textures"] = Json::array({{{"source", 0}}});
  b.doc["materials"] =
      Json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
  b.single(
      {{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv}}}, {"indices", ind}, {"material", 0}});
  return b;
}

void appendU32(std::string& out, uint32_t v) {
  for (int k = 0; k < 4; ++k) out += char((v >> (8 * k)) & 0xff);
}

// A GLB of `json` and the BIN chunk `bin` (each padded as the format asks).
std::string glb(std::string json, std::string bin) {
  while (json.size() % 4) json += ' ';
  while (bin.size() % 4) bin += '\0';
  std::string out = "glTF";
  appendU32(out, 2);
  appendU32(out, uint32_t(12 + 8 + json.size() + 8 + bin.size()));
  appendU32(out, uint32_t(json.size()));
  out += "JSON" + json;
  appendU32(out, uint32_t(bin.size()));
  out += std::string("BIN\0", 4) + bin;
  return out;
}

enum class Form { DataUri, ExternalFile, Glb };

// `b` written in `form` into `dir` as <name>.gltf (or .glb), with <name>.bin for an external file.
fs::path writeAs(const Builder& b, Form form, const TempDir& dir, const std::string& name) {
  Json doc = b.doc;
  const size_t length = b.bytes.size();
  switch (form) {
    case Form::DataUri:
      doc["buffers"] =
          Json::array({{{"byteLength", length},
                        {"uri", "data:application/octet-stream;base64," + base64(b.bytes)}}});
      return dir.write(name + ".gltf", doc.dump());
    case Form::ExternalFile:
      dir.write(name + ".bin", b.bytes);
      doc["buffers"] = Json::array({{{"byteLength", length}, {"uri", name + ".bin"}}});
      return dir.write(name + ".gltf", doc.dump());
    case Form::Glb:
      doc["buffers"] = Json::array({{{"byteLength", length}}});
      return dir.write(name + ".glb", glb(doc.dump(), b.bytes));
  }
  return {};
}

rt::Scene loadIn(const fs::path& file, const TempDir& dir,
                 std::shared_ptr<rt::SceneFiles> files = nullptr) {
  if (!files) files = std::make_shared<rt::SceneFiles>(dir.path(), false);
  std::vector<std::string> warnings;
  return rt::loadGltf(file, warnings, {.files = {.scene = files}});
}

std::string loadError(const fs::path& file, const TempDir& dir) {
  try {
    loadIn(file, dir);
  } catch (const rt::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

bool sameBits(const void* a, const void* b, size_t bytes) { return std::memcmp(a, b, bytes) == 0; }

void expectSameScene(const rt::Scene& a, const rt::Scene& b) {
  ASSERT_EQ(a.meshes.size(), b.meshes.size());
  for (size_t m = 0; m < a.meshes.size(); ++m) {
    const rt::TriangleMesh &x = a.meshes[m], &y = b.meshes[m];
    ASSERT_EQ(x.positions.size(), y.positions.size());
    EXPECT_TRUE(sameBits(x.positions.data(), y.positions.data(), x.positions.size() * 12));
    ASSERT_EQ(x.triangles, y.triangles);
    ASSERT_EQ(x.texcoords[0].size(), y.texcoords[0].size());
    EXPECT_TRUE(sameBits(x.texcoords[0].data(), y.texcoords[0].data(), x.texcoords[0].size() * 8));
  }
  ASSERT_EQ(a.images.size(), b.images.size());
  for (size_t i = 0; i < a.images.size(); ++i) {
    ASSERT_EQ(a.images[i].width, b.images[i].width);
    ASSERT_EQ(a.images[i].height, b.images[i].height);
    EXPECT_TRUE(sameBits(a.images[i].texels.data(), b.images[i].texels.data(),
                         a.images[i].texels.size() * sizeof(glm::vec4)));
  }
}

// ---- the same model three ways ----

TEST(GltfBufferFiles, DataUriExternalFileAndGlbLoadTheSameScene) {
  const TempDir dir("rt_gltf_buffers");
  const Builder b = texturedQuad();
  const rt::Scene fromUri = loadIn(writeAs(b, Form::DataUri, dir, "uri"), dir);
  // The quad and its texture arrived: the test compares something.
  ASSERT_EQ(fromUri.triangleCount(), 2u);
  ASSERT_EQ(fromUri.images.size(), 1u);
  ASSERT_EQ(fromUri.images[0].width, 2);
  EXPECT_GT(fromUri.images[0].texels[1].x, fromUri.images[0].texels[0].x);
  for (Form form : {Form::ExternalFile, Form::Glb}) {
    SCOPED_TRACE(int(form));
    expectSameScene(fromUri, loadIn(writeAs(b, form, dir, "m" + std::to_string(int(form))), dir));
  }
}

// Buffer 0 the BIN chunk, buffer 1 a file: the second triangle's positions come from the file.
TEST(GltfBufferFiles, AGlbReadsItsBinChunkAndAnExternalFileTogether) {
  const TempDir dir("rt_gltf_buffers");
  Builder b;
  const int first = b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  const std::vector<float> second = {0, 0, 5, 2, 0, 5, 0, 2, 5};
  dir.write("second.bin", std::string(reinterpret_cast<const char*>(second.data()), 36));
  b.doc["bufferViews"].push_back({{"buffer", 1}, {"byteLength", 36}});
  const int other = b.accessor(int(b.doc["bufferViews"].size()) - 1, kFloat, "VEC3", 3);
  b.doc["meshes"] = Json::array(
      {{{"primitives",
         {{{"attributes", {{"POSITION", first}}}}, {{"attributes", {{"POSITION", other}}}}}}}});
  b.doc["nodes"] = Json::array({{{"mesh", 0}}});
  b.doc["scenes"] = Json::array({{{"nodes", {0}}}});
  Json doc = b.doc;
  doc["buffers"] =
      Json::array({{{"byteLength", b.bytes.size()}}, {{"byteLength", 36}, {"uri", "second.bin"}}});
  const rt::Scene s = loadIn(dir.write("two.glb", glb(doc.dump(), b.bytes)), dir);
  ASSERT_EQ(s.meshes.size(), 2u);
  // Re-centring moves both alike: compare the edges, 1 and 2 long.
  EXPECT_EQ(s.meshes[0].positions[1].x - s.meshes[0].positions[0].x, 1.0f);
  EXPECT_EQ(s.meshes[1].positions[1].x - s.meshes[1].positions[0].x, 2.0f);
  EXPECT_EQ(s.meshes[1].positions[0].z - s.meshes[0].positions[0].z, 5.0f);
}

// ---- one read per file ----

TEST(GltfBufferFiles, SixtyBuffersNamingOneFileShareOneRead) {
  const TempDir dir("rt_gltf_buffers");
  const Builder b = texturedQuad();
  dir.write("shared.bin", b.bytes);
  Json doc = b.doc;
  for (int i = 0; i < 60; ++i)
    doc["buffers"].push_back({{"byteLength", b.bytes.size()}, {"uri", "shared.bin"}});
  // every view on a different buffer
  for (size_t v = 0; v < doc["bufferViews"].size(); ++v) doc["bufferViews"][v]["buffer"] = 59 - v;
  const fs::path file = dir.write("sixty.gltf", doc.dump());
  auto files = std::make_shared<rt::SceneFiles>(dir.path(), false);
  const rt::Scene s = loadIn(file, dir, files);
  expectSameScene(loadIn(writeAs(b, Form::DataUri, dir, "uri"), dir), s);
  EXPECT_EQ(files->filesRead(), 2u);  // the glTF and shared.bin
  EXPECT_EQ(files->bytesCounted(), fs::file_size(file) + b.bytes.size());
}

// ---- what a buffer's file must hold ----

TEST(GltfBufferFiles, AFileLongerThanItsByteLengthIsReadToTheByteLength) {
  const TempDir dir("rt_gltf_buffers");
  Builder b = texturedQuad();
  const fs::path reference = writeAs(b, Form::DataUri, dir, "uri");
  const fs::path file = writeAs(b, Form::ExternalFile, dir, "long");
  dir.write("long.bin", b.bytes + std::string(100, '\xff'));
  expectSameScene(loadIn(reference, dir), loadIn(file, dir));
}

TEST(GltfBufferFiles, AFileShorterThanItsByteLengthIsRefusedWithBothSizes) {
  const TempDir dir("rt_gltf_buffers");
  Builder b = texturedQuad();
  const fs::path file = writeAs(b, Form::ExternalFile, dir, "short");
  dir.write("short.bin", b.bytes.substr(0, b.bytes.size() - 1));
  const std::string message = loadError(file, dir);
  EXPECT_CONTAINS(message, file.string() + ": buffers[0].uri \"short.bin\": the file holds " +
                               std::to_string(b.bytes.size() - 1) +
                               " bytes, fewer than the buffer's byteLength " +
                               std::to_string(b.bytes.size()));
}

// RFC 3986: %XX is a byte, '+' is itself (tinygltf would read "a b.bin" for "a+b.bin").
TEST(GltfBufferFiles, UrisArePercentDecodedAndAPlusIsItself) {
  const TempDir dir("rt_gltf_buffers");
  const Builder b = texturedQuad();
  const rt::Scene reference = loadIn(writeAs(b, Form::DataUri, dir, "uri"), dir);
  for (const auto& [uri, name] : {std::pair{"a%20b.bin", "a b.bin"},
                                  {"a+b.bin", "a+b.bin"},
                                  {"%C3%A9t%C3%A9.bin", "\xc3\xa9t\xc3\xa9.bin"}}) {
    SCOPED_TRACE(uri);
    dir.write(name, b.bytes);
    Json doc = b.doc;
    doc["buffers"] = Json::array({{{"byteLength", b.bytes.size()}, {"uri", uri}}});
    expectSameScene(reference, loadIn(dir.write("named.gltf", doc.dump()), dir));
    fs::remove(dir.path() / name);
  }
}

TEST(GltfBufferFiles, AMissingBufferFileIsNamedWithItsPlace) {
  const TempDir dir("rt_gltf_buffers");
  const Builder b = texturedQuad();
  const fs::path file = writeAs(b, Form::ExternalFile, dir, "gone");
  fs::remove(dir.path() / "gone.bin");
  EXPECT_CONTAINS(loadError(file, dir),
                  file.string() + ": buffers[0].uri \"gone.bin\": cannot read");
}

// ---- the plan ----

TEST(GltfBufferPlan, FilesAndTheBinChunkAreRtsDataUrisStayTinygltfs) {
  const std::string data = "data:application/octet-stream;base64,AAAA";
  const Json doc = {{"buffers",
                     {{{"byteLength", 4}, {"uri", "a%20b.bin"}},
                      {{"byteLength", 3}, {"uri", data}},
                      {{"byteLength", 8}}}}};
  const BufferPlan gltf = planBuffers(doc.dump(), false);
  ASSERT_EQ(gltf.own.size(), 1u);  // a .gltf's buffer without a uri is tinygltf's to refuse
  EXPECT_EQ(gltf.own[0].buffer, 0u);
  EXPECT_EQ(gltf.own[0].uri, "a b.bin");
  EXPECT_EQ(gltf.own[0].byteLength, 4u);
  const Json rewritten = Json::parse(gltf.json);
  EXPECT_EQ(rewritten["buffers"][1], doc["buffers"][1]);
  EXPECT_EQ(rewritten["buffers"][0]["byteLength"], 1);
  EXPECT_TRUE(rewritten["buffers"][0]["uri"].get<std::string>().rfind("data:", 0) == 0);

  const BufferPlan binary = planBuffers(doc.dump(), true);
  ASSERT_EQ(binary.own.size(), 2u);
  EXPECT_TRUE(binary.own[1].bin);
  EXPECT_EQ(binary.own[1].buffer, 2u);
  EXPECT_EQ(binary.own[1].byteLength, 8u);
}

TEST(GltfBufferPlan, NothingToTakeOrJsonThatDoesNotParseLeavesTheFileAsItIs) {
  EXPECT_TRUE(
      planBuffers(
          R"({"buffers":[{"byteLength":3,"uri":"data:application/octet-stream;base64,AAAA"}]})",
          false)
          .json.empty());
  EXPECT_TRUE(planBuffers(R"({"buffers":[{"byteLength":3,"uri":"a.bin"}],)", false).json.empty());
  // a byteLength checkGltfJson refuses (and tinygltf would read as 0) stays for those to report
  EXPECT_TRUE(planBuffers(R"({"buffers":[{"byteLength":-3,"uri":"a.bin"}]})", false).own.empty());
  EXPECT_TRUE(planBuffers(R"({"buffers":[{"byteLength":2.5,"uri":"a.bin"}]})", false).own.empty());
}

TEST(GltfBufferPlan, OnlyImagesInViewsOfTakenBuffersPointAtThePlaceholder) {
  const Json doc = {
      {"buffers",
       {{{"byteLength", 16}, {"uri", "a.bin"}},
        {{"byteLength", 3}, {"uri", "data:application/octet-stream;base64,AAAA"}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteLength", 8}, {"byteOffset", 8}}, {{"buffer", 1}, {"byteLength", 3}}}},
      {"images",
       {{{"bufferView", 0}, {"mimeType", "image/png"}},
        {{"bufferView", 1}, {"mimeType", "image/png"}},
        {{"bufferView", 7}, {"mimeType", "image/png"}},
        {{"uri", "x.png"}}}}};
  const BufferPlan plan = planBuffers(doc.dump(), false);
  ASSERT_EQ(plan.images.size(), 1u);
  EXPECT_EQ(plan.images[0], (std::pair<size_t, int>{0, 0}));
  EXPECT_TRUE(plan.placeholderView);
  const Json j = Json::parse(plan.json);
  ASSERT_EQ(j["buffers"].size(), 3u);
  ASSERT_EQ(j["bufferViews"].size(), 3u);
  EXPECT_EQ(j["bufferViews"][2]["buffer"], 2);
  EXPECT_EQ(j["bufferViews"][2]["byteLength"], 1);
  EXPECT_EQ(j["images"][0]["bufferView"], 2);
  EXPECT_EQ(j["images"][1], doc["images"][1]);
  EXPECT_EQ(j["images"][2], doc["images"][2]);  // tinygltf still names the missing view
  EXPECT_EQ(j["images"][3], doc["images"][3]);
}

TEST(GltfBufferPlan, PercentDecoding) {
  EXPECT_EQ(percentDecoded("a%20b"), "a b");
  EXPECT_EQ(percentDecoded("a+b"), "a+b");
  EXPECT_EQ(percentDecoded("%41%4a%4A"), "AJJ");
  EXPECT_EQ(percentDecoded("%zz%4"), "%zz%4");
  EXPECT_EQ(percentDecoded("x%"), "x%");
  EXPECT_EQ(percentDecoded("%00").size(), 1u);
}

}  // namespace
