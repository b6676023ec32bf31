// Hostile and broken files: each gives an InputError naming the file and the place, never a crash
// or an allocation sized from an unchecked count.
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "gltf_builder.h"
#include "gltf_loader.h"
#include "input_error.h"
#include "model_files.h"
#include "scene_load_error.h"
#include "scene_loader.h"
#include "temp_dir.h"

namespace {

namespace fs = std::filesystem;
using rt::test::Builder;
using rt::test::Json;
using rt::test::kFloat;
using rt::test::loadError;

#define EXPECT_CONTAINS(text, part)                          \
  EXPECT_NE(std::string(text).find(part), std::string::npos) \
      << "expected to find: " << (part) << "\n in: " << (text)

const std::vector<float> kTriangle = {0, 0, 0, 1, 0, 0, 0, 1, 0};

// A fresh folder per test, removed afterwards.
class Folder : public ::testing::Test {
 protected:
  const rt::test::TempDir tmp_{"rt_hostile"};
  const fs::path dir_ = tmp_.path() / "model";  // its parent lies outside the model's folder
  void SetUp() override { fs::create_directories(dir_); }
  fs::path write(const fs::path& file, const std::string& bytes) { return tmp_.write(file, bytes); }
  std::string error(const fs::path& file, const rt::FileAccess& access = {}) {
    return rt::test::sceneLoadError(file, access);
  }
};

// A triangle glTF whose one buffer is the external file `uri`, holding the positions.
Json externalBufferGltf(const std::string& uri) {
  return {{"asset", {{"version", "2.0"}}},
          {"buffers", {{{"byteLength", 36}, {"uri", uri}}}},
          {"bufferViews", {{{"buffer", 0}, {"byteLength", 36}}}},
          {"accessors",
           {{{"bufferView", 0}, {"componentType", kFloat}, {"type", "VEC3"}, {"count", 3}}}},
          {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}}}}}}},
          {"nodes", {{{"mesh", 0}}}},
          {"scenes", {{{"nodes", {0}}}}}};
}

std::string triangleBytes() {
  return std::string(reinterpret_cast<const char*>(kTriangle.data()), 36);
}

// ---- the node hierarchy ----

TEST(HostileGltf, NodeWithTwoParentsIsAnError) {
  Builder b;
  b.single({{"attributes", {{"POSITION", b.positions(kTriangle)}}}});
  b.doc["nodes"].push_back({{"children", {0}}});
  b.doc["nodes"].push_back({{"children", {0}}});
  b.doc["scenes"][0]["nodes"] = {1, 2};
  const std::string e = loadError(b, "two_parents");
  EXPECT_CONTAINS(e, "nodes[0]: has two parents (nodes[1].children[0] and nodes[2].children[0])");
}

TEST(HostileGltf, RootThatIsAlsoAChildIsAnError) {
  Builder b;
  b.single({{"attributes", {{"POSITION", b.positions(kTriangle)}}}});
  b.doc["nodes"].push_back({{"children", {0}}});
  b.doc["scenes"][0]["nodes"] = {1, 0};
  EXPECT_CONTAINS(loadError(b, "root_child"),
                  "scenes[0].nodes[1]: node 0 is not a root: nodes[1] lists it as a child");
}

TEST(HostileGltf, RootWithAnUnreachedParentIsAnError) {
  // The scene names only node 0, but node 1, which no scene reaches, lists node 0 as its child.
  Builder b;
  b.single({{"attributes", {{"POSITION", b.positions(kTriangle)}}}});
  b.doc["nodes"].push_back({{"children", {0}}});
  EXPECT_CONTAINS(loadError(b, "root_parent"),
                  "scenes[0].nodes[0]: node 0 is not a root: nodes[1] lists it as a child");
}

TEST(HostileGltf, UnreachedNodeWithTwoParentsIsAnError) {
  // The scene places only node 0; nodes 1 and 2 both claim node 3, which no scene reaches.
  Builder b;
  b.single({{"attributes", {{"POSITION", b.positions(kTriangle)}}}});
  b.doc["nodes"].push_back({{"children", {3}}});
  b.doc["nodes"].push_back({{"children", {3}}});
  b.doc["nodes"].push_back(Json::object());
  EXPECT_CONTAINS(loadError(b, "unreached_two_parents"),
                  "nodes[3]: has two parents (nodes[1].children[0] and nodes[2].children[0])");
}

TEST(HostileGltf, UnreachedCycleIsAnError) {
  // Nodes 1 and 2 are each other's child: one parent each, no root, and no scene reaches them.
  Builder b;
  b.single({{"attributes", {{"POSITION", b.positions(kTriangle)}}}});
  b.doc["nodes"].push_back({{"children", {2}}});
  b.doc["nodes"].push_back({{"children", {1}}});
  EXPECT_CONTAINS(loadError(b, "unreached_cycle"),
                  "the node hierarchy has a cycle through this node");
}

// ---- alignment ----

TEST(HostileGltf, AccessorOffsetNotAMultipleOfTheComponentSize) {
  Builder b;
  const int view = b.view(std::vector<float>(12, 0.0f));
  b.single({{"attributes", {{"POSITION", b.accessor(view, kFloat, "VEC3", 3, false, 2)}}}});
  EXPECT_CONTAINS(loadError(b, "offset"),
                  "accessors[0].byteOffset: 2 is not a multiple of the component size 4");
}

TEST(HostileGltf, ViewOffsetPlusAccessorOffsetNotAligned) {
  Builder b;
  b.view(std::vector<float>(12, 0.0f));
  b.doc["bufferViews"][0]["byteOffset"] = 2;
  b.doc["bufferViews"][0]["byteLength"] = 46;
  b.single({{"attributes", {{"POSITION", b.accessor(0, kFloat, "VEC3", 3, false, 4)}}}});
  EXPECT_CONTAINS(loadError(b, "view_offset"),
                  "accessors[0]: bufferViews[0].byteOffset + byteOffset = 6 is not a multiple");
}

TEST(HostileGltf, StrideNotAMultipleOfFourOrShorterThanTheElement) {
  Builder b;
  const int view = b.view(std::vector<float>(12, 0.0f), 14);
  b.single({{"attributes", {{"POSITION", b.accessor(view, kFloat, "VEC3", 3)}}}});
  // tinygltf's check
  EXPECT_CONTAINS(loadError(b, "stride"), "`byteStride' must be the multiple of 4 : 14");
  b.doc["bufferViews"][0]["byteStride"] = 8;
  EXPECT_CONTAINS(loadError(b, "stride8"),
                  "bufferViews[0]: byteStride 8 does not suit accessors[0]");
}

// ---- absurd counts, under an address-space limit ----

// Runs `body` in a child limited to 2 GiB of address space, so that an allocation sized from a
// hostile count fails the test (bad_alloc, or a crash) rather than passing unseen. Returns the
// InputError's message, or what went wrong instead.
template <class F>
std::string underAddressLimit(F body) {
  int fds[2];
  if (pipe(fds) != 0) return "pipe failed";
  const pid_t child = fork();
  if (child < 0) return "fork failed";
  if (child == 0) {
    close(fds[0]);
    const rlimit limit{rlim_t(2) << 30, rlim_t(2) << 30};
    std::string report;
#if defined(__SANITIZE_ADDRESS__)
    // AddressSanitizer's shadow memory needs far more address space than the limit: under
    // `make test-asan` its own cap (max_allocation_size_mb=2048, allocator_may_return_null=1)
    // makes an oversized allocation fail instead.
    const bool limited = true;
    (void)limit;
#else
    const bool limited = setrlimit(RLIMIT_AS, &limit) == 0;
#endif
    if (!limited) {
      report = "setrlimit failed";
    } else {
      try {
        body();
        report = "(no error)";
      } catch (const rt::InputError& e) {
        report = e.what();
      } catch (const std::exception& e) {
        report = std::string("not an InputError: ") + e.what();
      }
    }
    const ssize_t n = write(fds[1], report.data(), report.size());
    _exit(n == ssize_t(report.size()) ? 0 : 1);
  }
  close(fds[1]);
  std::string report;
  char buffer[1024];
  for (ssize_t n; (n = read(fds[0], buffer, sizeof buffer)) > 0;) report.append(buffer, size_t(n));
  close(fds[0]);
  int status = 0;
  waitpid(child, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return "child status " + std::to_string(status) + ": " + report;
  return report;
}

TEST(HostileGltf, HugeCountWithABufferViewIsRefusedBeforeAllocating) {
  Builder b;
  b.single({{"attributes",
             {{"POSITION", b.accessor(b.view(kTriangle), kFloat, "VEC3", 1000000000000)}}}});
  const std::string e = underAddressLimit([&] { rt::test::load(b, "huge_view"); });
  EXPECT_CONTAINS(e, "accessors[0]: 1000000000000 elements of 12 bytes");
}

// A sparse part writing (1, 1, 1) to vertex 1 of an accessor, its bytes appended to b's buffer.
Json sparseValue(Builder& b) {
  return {{"count", 1},
          {"indices", {{"bufferView", b.view(std::vector<uint32_t>{1})}, {"componentType", 5125}}},
          {"values", {{"bufferView", b.view(std::vector<float>{1, 1, 1})}}}};
}

TEST(HostileGltf, HugeCountWithoutABufferViewIsRefusedBeforeAllocating) {
  Builder b;
  b.view(kTriangle);
  b.single({{"attributes", {{"POSITION", b.accessor(-1, kFloat, "VEC3", 1000000000000)}}}});
  b.doc["accessors"][0]["sparse"] = sparseValue(b);  // else skipped, all at the origin
  const std::string e = underAddressLimit([&] { rt::test::load(b, "huge_unbacked"); });
  EXPECT_CONTAINS(e, "accessors[0]: count 1000000000000 without a bufferView exceeds 16777216");
}

TEST(HostileGltf, HugeIndexCountIsRefusedBeforeAllocating) {
  Builder b;
  const int pos = b.positions(kTriangle);
  const int indices =
      b.accessor(b.view(std::vector<uint32_t>{0, 1, 2}), rt::test::kUInt, "SCALAR", 4000000000);
  b.single({{"attributes", {{"POSITION", pos}}}, {"indices", indices}});
  const std::string e = underAddressLimit([&] { rt::test::load(b, "huge_indices"); });
  EXPECT_CONTAINS(e, "accessors[1]: 4000000000 elements of 4 bytes");
}

TEST(HostileGltf, SparseCountBeyondCountIsAnError) {
  Builder b;
  const int pos = b.positions(kTriangle);
  const int view = b.view(std::vector<uint32_t>{0, 1, 2, 3});
  b.doc["accessors"][pos]["sparse"] = {
      {"count", 1000000000},
      {"indices", {{"bufferView", view}, {"componentType", rt::test::kUInt}}},
      {"values", {{"bufferView", view}}}};
  b.single({{"attributes", {{"POSITION", pos}}}});
  const std::string e = underAddressLimit([&] { rt::test::load(b, "sparse_count"); });
  EXPECT_CONTAINS(e, "accessors[0].sparse: count 1000000000 not in [1, 3]");
}

// ---- GLB ----

void put32(std::string& s, uint32_t v) {
  for (int k = 0; k < 4; ++k) s += char((v >> (8 * k)) & 0xff);
}

// A GLB of `json` (padded with spaces) and `bin` (padded with zeros), the header's length as given
// or the true one.
std::string glb(std::string json, std::string bin, int64_t declaredLength = -1) {
  while (json.size() % 4) json += ' ';
  while (bin.size() % 4) bin += '\0';
  std::string body;
  put32(body, uint32_t(json.size()));
  put32(body, 0x4E4F534A);
  body += json;
  if (!bin.empty()) {
    put32(body, uint32_t(bin.size()));
    put32(body, 0x004E4942);
    body += bin;
  }
  std::string out = "glTF";
  put32(out, 2);
  put32(out, declaredLength >= 0 ? uint32_t(declaredLength) : uint32_t(12 + body.size()));
  return out + body;
}

Json glbTriangle(size_t byteLength = 36) {
  Json doc = externalBufferGltf("");
  doc["buffers"][0].erase("uri");
  doc["buffers"][0]["byteLength"] = byteLength;
  return doc;
}

class HostileGlb : public Folder {};

TEST_F(HostileGlb, AWellFormedOneLoads) {
  std::vector<std::string> warnings;
  EXPECT_EQ(
      rt::loadGltf(write(dir_ / "ok.glb", glb(glbTriangle().dump(), triangleBytes())), warnings)
          .triangleCount(),
      1u);
}

TEST_F(HostileGlb, TruncatedFile) {
  const std::string whole = glb(glbTriangle().dump(), triangleBytes());
  EXPECT_CONTAINS(error(write(dir_ / "a.glb", whole.substr(0, 10))),
                  "GLB truncated: 10 bytes, the header needs 12");
  EXPECT_CONTAINS(error(write(dir_ / "b.glb", whole.substr(0, whole.size() - 8))),
                  "GLB truncated: the header declares");
}

TEST_F(HostileGlb, ChunkLengthPastTheEnd) {
  std::string bytes = glb(glbTriangle().dump(), triangleBytes());
  const size_t binHeader = 20 + ((glbTriangle().dump().size() + 3) / 4) * 4;
  // 40 bytes claimed, 36 present: tinygltf 2.7 alone would read past the end
  bytes[binHeader] = char(40);
  const std::string e = error(write(dir_ / "c.glb", bytes));
  EXPECT_CONTAINS(e, "c.glb: GLB chunk 1 at byte");
  EXPECT_CONTAINS(e, "length 40 runs past the end of the file");
}

TEST_F(HostileGlb, JsonChunkThatIsNotJson) {
  const std::string e = error(write(dir_ / "d.glb", glb("{not json at all", triangleBytes())));
  EXPECT_CONTAINS(e, "d.glb: ");
  EXPECT_EQ(e.find("(no error)"), std::string::npos);
  EXPECT_CONTAINS(e, "parse error at line 1, column 3");  // tinygltf's JSON parser
}

TEST_F(HostileGlb, BinChunkShorterThanBufferZero) {
  const std::string e =
      error(write(dir_ / "e.glb", glb(glbTriangle(1000).dump(), triangleBytes())));
  EXPECT_CONTAINS(e, "e.glb: ");
  EXPECT_CONTAINS(e, "byteLength");
}

TEST_F(HostileGlb, BufferByteLengthZeroOrPastTheBinChunkIsLocated) {
  // byteLength 0 made tinygltf's memcpy target data.at(0) throw std::out_of_range (exit 1)
  EXPECT_CONTAINS(error(write(dir_ / "zero.glb", glb(glbTriangle(0).dump(), triangleBytes()))),
                  "zero.glb: buffers[0].byteLength: 0 must be an integer of at least 1");
  EXPECT_CONTAINS(error(write(dir_ / "past.glb", glb(glbTriangle(40).dump(), triangleBytes()))),
                  "past.glb: buffers[0].byteLength: 40 bytes: more than the GLB's BIN chunk "
                  "holds (36 bytes)");
  EXPECT_CONTAINS(error(write(dir_ / "nobin.glb", glb(glbTriangle().dump(), ""))),
                  "nobin.glb: buffers[0].byteLength: a buffer without a uri, and the GLB has no "
                  "BIN chunk to hold it");
  // 2^62: tinygltf named no place ("Failed to decode 'uri'" for a data URI)
  Json huge = glbTriangle();
  huge["buffers"][0]["byteLength"] = uint64_t(1) << 62;
  EXPECT_CONTAINS(error(write(dir_ / "huge.glb", glb(huge.dump(), triangleBytes()))),
                  "huge.glb: buffers[0].byteLength: 4611686018427387904 bytes: more than the "
                  "largest file rt reads (2147483648 bytes)");
}

TEST(HostileGltf, SharedUnbackedAccessorIsRefusedAtItsSecondUse) {
  // 64 primitives reading one 2^24-vertex accessor without a bufferView: 64 meshes of 2^24
  // vertices (12 bytes each) and 2^24 / 3 triangles (12 bytes each) would be built, 16 GiB; six
  // of them (a 482-byte file) fit the decoding budget and took 3.7 s. The elements built from
  // accessors without a bufferView are bounded like the accessors: the second use is refused
  // from the counts while reserving, nothing decoded, under a 2 GiB address limit.
  Builder b;
  b.view(kTriangle);
  const size_t n = size_t(1) << 24;
  const int shared = b.accessor(-1, kFloat, "VEC3", n);
  b.doc["accessors"][size_t(shared)]["sparse"] = sparseValue(b);  // else skipped: all at the origin
  Json primitives = Json::array();
  for (int i = 0; i < 64; ++i) primitives.push_back({{"attributes", {{"POSITION", shared}}}});
  b.single(primitives[0]);
  b.doc["meshes"][0]["primitives"] = primitives;
  const std::string e = underAddressLimit([&] { rt::test::load(b, "shared_unbacked"); });
  EXPECT_CONTAINS(e,
                  "shared_unbacked.gltf: meshes[0].primitives[1].attributes.POSITION: "
                  "accessors[0] has no bufferView: the file's meshes would build more than "
                  "16777216 elements from accessors without one");
}

TEST(HostileGltf, PositionsWithNeitherABufferViewNorSparseValuesAreSkippedUndecoded) {
  // Every vertex is the origin: no triangle could survive validation. One primitive of 2^24 such
  // vertices (a 270-byte fuzz find) took 0.7 s and 747 MB to build and drop; it is skipped with
  // a warning before anything is decoded (so under a 2 GiB address limit too).
  Builder b;
  b.view(kTriangle);
  b.single({{"attributes", {{"POSITION", b.accessor(-1, kFloat, "VEC3", size_t(1) << 24)}}}});
  EXPECT_EQ(underAddressLimit([&] { rt::test::load(b, "at_origin"); }), "(no error)");
  std::vector<std::string> warnings;
  EXPECT_EQ(rt::test::load(b, "at_origin", &warnings).triangleCount(), 0u);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_CONTAINS(warnings[0],
                  "meshes[0].primitives[0].attributes.POSITION: accessors[0] has "
                  "neither a bufferView nor sparse values: every vertex is at the "
                  "origin; skipped");
  // With one sparse value the primitive is built (3 vertices here), then validated: its one
  // triangle, two corners at the origin, is dropped as zero-area.
  b.doc["accessors"][0]["count"] = 3;
  b.doc["accessors"][0]["sparse"] = sparseValue(b);
  warnings.clear();
  rt::test::load(b, "one_sparse", &warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_CONTAINS(warnings[0], "dropped 1 of 1 triangles (1 zero-area)");
}

TEST(HostileGltf, SharedAccessorIsRefusedWhenItsMeshesPassTheBudget) {
  // 64 primitives reading one 3-vertex accessor, under a budget of 10 meshes (36 bytes of
  // positions and 12 of the triangle each, after the 36 bytes of the decoded accessor... counted
  // from the accessors while reserving, before anything is built).
  Builder b;
  const int shared = b.positions(kTriangle);
  Json primitives = Json::array();
  for (int i = 0; i < 64; ++i) primitives.push_back({{"attributes", {{"POSITION", shared}}}});
  b.single(primitives[0]);
  b.doc["meshes"][0]["primitives"] = primitives;
  const size_t perMesh = 3 * 12 + 12;
  const std::string e = loadError(b, "shared_backed", {.maxDecodedBytes = 10 * perMesh});
  EXPECT_CONTAINS(e,
                  "shared_backed.gltf: meshes[0].primitives[10].attributes.POSITION: "
                  "building its mesh from accessors[0]: " +
                      std::to_string(perMesh) + " more bytes would pass the budget of " +
                      std::to_string(10 * perMesh));
  EXPECT_CONTAINS(e, "(" + std::to_string(10 * perMesh) + " so far)");
}

TEST(HostileGltf, UnbackedAccessorsAreBoundedPerFile) {
  // Each within 2^24 elements, together over: the second is refused before it is allocated (by
  // the elements the meshes would build from them, counted before anything is decoded).
  Builder b;
  const int small = b.accessor(-1, kFloat, "VEC3", 8);
  const int big = b.accessor(-1, kFloat, "VEC3", (size_t(1) << 24) - 4);
  for (int a : {small, big}) b.doc["accessors"][size_t(a)]["sparse"] = sparseValue(b);
  b.view(kTriangle);
  b.single({{"attributes", {{"POSITION", small}}}});
  Json second = {{"attributes", {{"POSITION", big}}}};
  b.doc["meshes"][0]["primitives"].push_back(second);
  EXPECT_CONTAINS(loadError(b, "unbacked_total"),
                  "meshes[0].primitives[1].attributes.POSITION: accessors[1] has no bufferView: "
                  "the file's meshes would build more than 16777216 elements from accessors "
                  "without one");
}

// ---- file access ----

class HostileFiles : public Folder {};

TEST_F(HostileFiles, ExternalBufferInsideTheFolderLoads) {
  write(dir_ / "tri.bin", triangleBytes());
  std::vector<std::string> warnings;
  EXPECT_EQ(rt::loadGltf(write(dir_ / "a.gltf", externalBufferGltf("tri.bin").dump()), warnings)
                .triangleCount(),
            1u);
}

TEST_F(HostileFiles, UriOutsideTheFolderIsRefusedUnlessAllowed) {
  write(dir_.parent_path() / "tri.bin", triangleBytes());
  const fs::path file = write(dir_ / "a.gltf", externalBufferGltf("../tri.bin").dump());
  EXPECT_CONTAINS(error(file), "uri \"../tri.bin\": outside the model's folder");
  EXPECT_EQ(error(file, {.allowOutsidePaths = true}), "(no error)");
}

TEST_F(HostileFiles, SymbolicLinkOutOfTheFolderIsRefused) {
  fs::create_symlink("/dev/zero", dir_ / "zero.bin");
  EXPECT_CONTAINS(error(write(dir_ / "a.gltf", externalBufferGltf("zero.bin").dump())),
                  "uri \"zero.bin\": outside");
}

TEST_F(HostileFiles, DeviceOrFifoIsNotARegularFile) {
  ASSERT_EQ(mkfifo((dir_ / "fifo.bin").c_str(), 0600), 0);
  EXPECT_CONTAINS(error(write(dir_ / "a.gltf", externalBufferGltf("fifo.bin").dump())),
                  "not a regular file");
  EXPECT_CONTAINS(error(write(dir_ / "b.gltf", externalBufferGltf("fifo.bin").dump()),
                        {.allowOutsidePaths = true}),
                  "not a regular file");
  std::vector<unsigned char> bytes;
  std::string why;
  EXPECT_FALSE(rt::readModelFile("/dev/zero", bytes, why));
  EXPECT_EQ(why, "not a regular file");
}

TEST_F(HostileFiles, MissingExternalBufferIsNamed) {
  EXPECT_CONTAINS(error(write(dir_ / "a.gltf", externalBufferGltf("missing.bin").dump())),
                  "uri \"missing.bin\": cannot read");
}

TEST_F(HostileFiles, MissingExternalImageIsNamed) {
  Json doc = externalBufferGltf("tri.bin");
  write(dir_ / "tri.bin", triangleBytes());
  doc["images"] = {{{"uri", "missing.png"}}};
  EXPECT_CONTAINS(error(write(dir_ / "a.gltf", doc.dump())), "uri \"missing.png\": cannot read");
}

TEST_F(HostileFiles, SceneFileThatIsAFifoIsRefused) {
  ASSERT_EQ(mkfifo((dir_ / "scene.json").c_str(), 0600), 0);
  EXPECT_CONTAINS(error(dir_ / "scene.json"), "scene.json: cannot open: not a regular file");
}

TEST_F(HostileFiles, JsonSceneMeshOutsideItsFolderIsRefusedUnlessAllowed) {
  write(dir_.parent_path() / "tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  for (const std::string& path :
       {std::string("../tri.obj"), (dir_.parent_path() / "tri.obj").string()}) {
    const fs::path scene =
        write(dir_ / "scene.json", Json{{"objects", {{{"type", "mesh"}, {"file", path}}}}}.dump());
    EXPECT_CONTAINS(error(scene),
                    "/objects/0/file: \"" + path + "\" lies outside the scene's folder");
    EXPECT_EQ(error(scene, {.allowOutsidePaths = true}), "(no error)");
  }
  // An absolute path that leads inside is inside.
  write(dir_ / "in.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_EQ(
      error(write(
          dir_ / "scene.json",
          Json{{"objects", {{{"type", "mesh"}, {"file", (dir_ / "in.obj").string()}}}}}.dump())),
      "(no error)");
}

TEST_F(HostileFiles, JsonSceneGltfOutsideItsFolderIsRefused) {
  const fs::path scene =
      write(dir_ / "scene.json", R"({"objects": [{"type": "mesh", "file": "../x.gltf"}]})");
  EXPECT_CONTAINS(error(scene), "/objects/0/file: \"../x.gltf\" lies outside the scene's folder");
}

TEST_F(HostileFiles, RenderExitsWithStatusTwoAndTheFlagAllows) {
  write(dir_.parent_path() / "tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const fs::path scene =
      write(dir_ / "scene.json", R"({"objects": [{"type": "mesh", "file": "../tri.obj"}]})");
  const std::string base = std::string(RT_BINARY) + " render " + scene.string() +
                           " --quiet --width 4 --height 4 -o " + (dir_ / "out.png").string() +
                           " >/dev/null 2>&1";
  int status = std::system(base.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << status;
  status = std::system((base + " --allow-outside-paths").c_str());
  // (the redirection comes first, the flag after it still reaches rt)
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
}

// ---- JSON nesting through the whole loader ----

TEST_F(HostileFiles, JsonNestingAtTheLimitParsesAndOnePastIsRefused) {
  auto nested = [](int levels) {  // the root object plus levels − 1 arrays under "objects"
    return "{\"objects\": " + std::string(size_t(levels - 1), '[') +
           std::string(size_t(levels - 1), ']') + "}";
  };
  const std::string atLimit = error(write(dir_ / "a.json", nested(64)));
  // refused later, for its content
  EXPECT_EQ(atLimit.find("nesting"), std::string::npos) << atLimit;
  EXPECT_CONTAINS(atLimit, "/objects/0");
  EXPECT_CONTAINS(error(write(dir_ / "b.json", nested(65))),
                  "b.json: nesting deeper than 64 levels");
}

}  // namespace

// ---- images and placements ----

namespace hostile_images {

// A triangle textured from image 0, which lives in bufferView `view` of the one buffer.
void texturedTriangle(Builder& b) {
  const int pos = b.positions(kTriangle);
  const int uv = b.accessor(b.view(std::vector<float>{0, 0, 1, 0, 0, 1}), kFloat, "VEC2", 3);
  b.doc["materials"] =
      Json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
  b.doc["textures"] = Json::array({{{"source", 0}}});
  b.single({{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv}}}, {"material", 0}});
}

}  // namespace hostile_images

TEST(HostileGltf, ImageBufferViewPastItsBufferIsAnErrorNotARead) {
  // tinygltf hands the image callback &buffer[byteOffset] with byteLength unchecked: 200 MB past
  // a buffer of a few dozen bytes once read memory beyond it (a segfault).
  Builder b;
  hostile_images::texturedTriangle(b);
  b.doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 200000000}});
  b.doc["images"] = Json::array(
      {{{"bufferView", int(b.doc["bufferViews"].size()) - 1}, {"mimeType", "image/png"}}});
  EXPECT_CONTAINS(loadError(b, "image_view"), "run past the end of buffer 0");
}

TEST(HostileGltf, ImageThatIsNotPngOrJpegIsRefused) {
  // Any other format (a float TIFF, an EXR) would reach a decoder glTF never asks for.
  Builder b;
  hostile_images::texturedTriangle(b);
  const std::string tiff = std::string("II*\0", 4) + std::string(60, '\0');
  b.doc["images"] = Json::array({{{"uri", "data:image/png;base64," + rt::test::base64(tiff)}}});
  EXPECT_CONTAINS(loadError(b, "tiff"), "images[0]: not a PNG, JPEG or WebP image");
}

namespace {

// One mesh of `primitives` primitives, each reading POSITION accessor `positions`, placed by one
// node through EXT_mesh_gpu_instancing at the TRANSLATION accessor `translations`.
void placeInstances(Builder& b, int primitives, int positions, int translations) {
  Json list = Json::array();
  for (int i = 0; i < primitives; ++i) list.push_back({{"attributes", {{"POSITION", positions}}}});
  b.doc["extensionsUsed"] = {"EXT_mesh_gpu_instancing"};
  b.doc["meshes"] = Json::array({{{"primitives", list}}});
  Json node = {{"mesh", 0}};
  node["extensions"]["EXT_mesh_gpu_instancing"]["attributes"] = {{"TRANSLATION", translations}};
  b.doc["nodes"] = Json::array({node});
  b.doc["scenes"] = Json::array({{{"nodes", {0}}}});
}

}  // namespace

TEST(HostileGltf, GpuInstancesTimesPrimitivesAreCapped) {
  // 20,000 instances of a mesh of 64 primitives would build 1.28 million placements from a
  // file of a few hundred kilobytes.
  Builder b;
  const int pos = b.positions(kTriangle);
  std::vector<float> t(3 * 20000, 0.0f);
  for (size_t i = 0; i < 20000; ++i) t[3 * i] = float(i);
  placeInstances(b, 64, pos, b.accessor(b.view(t), kFloat, "VEC3", 20000));
  EXPECT_CONTAINS(loadError(b, "instances"),
                  "instances.gltf: nodes[0].extensions.EXT_mesh_gpu_instancing: 1280000 mesh "
                  "placements, over the budget of 1000000");
}

TEST(HostileGltf, PlacedTrianglesAreCountedFromDeclaredCounts) {
  // 10,000 instances of a mesh of 9 primitives whose unbacked positions declare 3·2^24 vertices:
  // 90,000 placements of 2^24 triangles, 1.5e12 placed triangles, refused from the counts
  // before anything is decoded.
  Builder b;
  b.positions(kTriangle);  // (a buffer with bytes in it)
  const int pos = b.accessor(-1, kFloat, "VEC3", 3u << 24);
  placeInstances(b, 9, pos, b.accessor(-1, kFloat, "VEC3", 10000));
  EXPECT_CONTAINS(loadError(b, "triangles"),
                  "triangles.gltf: nodes[0].extensions.EXT_mesh_gpu_instancing: 1509949440000 "
                  "placed triangles, over the budget of 2^37");
}

TEST(PlacementBudget, AdmitsAMillionPlacementsOfA100kTriangleMesh) {
  rt::PlacementCount count;
  count.add(1'000'000, 100'000);
  EXPECT_EQ(count.excess(), "");
  rt::PlacementCount over = count;
  over.add(1, 1);
  EXPECT_EQ(over.excess(), "1000001 mesh placements, over the budget of 1000000");
  rt::PlacementCount heavy;
  heavy.add(1024, (uint64_t(1) << 27) + 1);  // 2^37 + 1024
  EXPECT_NE(heavy.excess().find("placed triangles, over the budget of 2^37"), std::string::npos);
  rt::PlacementCount saturated;  // no wrap-around back into the budget
  saturated.add(~uint64_t(0), ~uint64_t(0));
  saturated.add(5, 5);
  EXPECT_EQ(saturated.placements, ~uint64_t(0));
  EXPECT_EQ(saturated.triangles, ~uint64_t(0));
}

TEST(HostileGltf, UnbackedTranslationsOfTwoToTheTwentyAreRefusedByTheRenderer) {
  // The corpus file: 576 bytes, 2^20 zero translations of one triangle (830 MB and 117 s at
  // 32×24 before the budget). rt exits 2 naming the file and the node.
  const std::string file =
      std::string(RT_SOURCE_DIR) + "/tests/fuzz/corpus/gltf/instances-2e20-unbacked.gltf";
  const std::string out = testing::TempDir() + "rt-instances-2e20.png";
  const std::string command = std::string(RT_BINARY) + " render " + file +
                              " --quiet --width 32 --height 24 -o " + out + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string text;
  for (int ch; (ch = std::fgetc(pipe)) != EOF;) text += char(ch);
  const int status = pclose(pipe);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << status << ": " << text;
  EXPECT_CONTAINS(text,
                  "instances-2e20-unbacked.gltf: nodes[0].extensions.EXT_mesh_gpu_instancing: "
                  "1048576 mesh placements, over the budget of 1000000");
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(HostileGltf, SparseOffsetsMustBeAlignedToTheirComponents) {
  Builder b;
  const int pos = b.positions(kTriangle);
  const int view = b.view(std::vector<uint16_t>{0, 1, 2, 3, 4, 5});
  const int values = b.view(std::vector<float>{1, 2, 3, 4, 5, 6, 7});
  b.doc["accessors"][pos]["sparse"] = {
      {"count", 1},
      {"indices", {{"bufferView", view}, {"byteOffset", 1}, {"componentType", rt::test::kUShort}}},
      {"values", {{"bufferView", values}}}};
  b.single({{"attributes", {{"POSITION", pos}}}});
  EXPECT_CONTAINS(
      loadError(b, "sparse_indices_offset"),
      "accessors[0].sparse.indices.byteOffset: 1 is not a multiple of the component size 2");
  b.doc["accessors"][pos]["sparse"]["indices"]["byteOffset"] = 2;
  b.doc["accessors"][pos]["sparse"]["values"]["byteOffset"] = 2;
  EXPECT_CONTAINS(
      loadError(b, "sparse_values_offset"),
      "accessors[0].sparse.values.byteOffset: 2 is not a multiple of the component size 4");
}

TEST(HostileGltf, UnbackedAccessorsAreBoundedInValuesToo) {
  // 2^24 VEC4 rotations without a bufferView would be 2^26 zeros (512 MiB of doubles) from a few
  // bytes of JSON. The only VEC4 accessor read is a GPU instance's ROTATION, so the placement
  // budget refuses it from its count before the bound on values (3 · 2^24) is reached.
  Builder b;
  const int tiny = b.positions(kTriangle);
  const int rotations = b.accessor(-1, kFloat, "VEC4", size_t(1) << 24);
  b.single({{"attributes", {{"POSITION", tiny}}}});
  b.doc["extensionsUsed"] = {"EXT_mesh_gpu_instancing"};
  b.doc["nodes"][0]["extensions"]["EXT_mesh_gpu_instancing"]["attributes"] = {
      {"ROTATION", rotations}};
  EXPECT_CONTAINS(loadError(b, "vec4"),
                  "vec4.gltf: nodes[0].extensions.EXT_mesh_gpu_instancing: 16777216 mesh "
                  "placements, over the budget of 1000000");
}
