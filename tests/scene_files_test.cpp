// The files a scene names: opened once beneath the folder of the file naming them (openat2, or
// the opened descriptor's real path where the kernel lacks it), so a symbolic link planted or
// swapped in never leads out; each file's bytes shared by every reference to it and counted
// against the scene's budget; names that are URIs, absolute or hold a NUL refused; symbolic link
// loops reported as loops.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "gltf_loader.h"
#include "input_error.h"
#include "model_files.h"
#include "obj_loader.h"
#include "scene_load_error.h"
#include "scene_loader.h"
#include "temp_dir.h"

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using rt::FileAccess;
using rt::ReadFailure;
using rt::SceneFiles;

#define EXPECT_CONTAINS(text, part)                          \
  EXPECT_NE(std::string(text).find(part), std::string::npos) \
      << "expected to find: " << (part) << "\n in: " << (text)

constexpr int kFloat = 5126;

// Each test runs twice: with openat2, and with the fallback that checks the opened descriptor's
// real path (the path taken where the kernel lacks openat2).
class SceneFilesTest : public ::testing::TestWithParam<bool> {
 protected:
  const rt::test::TempDir tmp_{"rt_files"};
  const fs::path dir_ = tmp_.path() / "scene";  // the scene's folder; its parent is "outside"
  void SetUp() override {
    SceneFiles::useOpenat2ForTesting(GetParam());
    fs::create_directories(dir_);
  }
  void TearDown() override { SceneFiles::useOpenat2ForTesting(true); }
  fs::path write(const fs::path& file, const std::string& bytes) { return tmp_.write(file, bytes); }
  std::string error(const fs::path& file, const rt::FileAccess& access = {}) {
    return rt::test::sceneLoadError(file, access);
  }
};

const std::string kObj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

std::string triangleBytes() {
  const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  return std::string(reinterpret_cast<const char*>(v), sizeof v);
}

// A triangle glTF whose `buffers` name `uris` (each the 36 bytes of positions; the first is used).
Json bufferGltf(const std::vector<std::string>& uris) {
  Json buffers = Json::array();
  for (const std::string& uri : uris) buffers.push_back({{"byteLength", 36}, {"uri", uri}});
  return {{"asset", {{"version", "2.0"}}},
          {"buffers", buffers},
          {"bufferViews", {{{"buffer", 0}, {"byteLength", 36}}}},
          {"accessors",
           {{{"bufferView", 0}, {"componentType", kFloat}, {"type", "VEC3"}, {"count", 3}}}},
          {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}}}}}}},
          {"nodes", {{{"mesh", 0}}}},
          {"scenes", {{{"nodes", {0}}}}}};
}

// The triangle glTF with `images` naming `uris` (no material uses them).
Json imageGltf(const std::vector<std::string>& uris) {
  Json doc = bufferGltf({"tri.bin"});
  for (const std::string& uri : uris) doc["images"].push_back({{"uri", uri}});
  return doc;
}

std::string meshScene(const std::string& file) {
  return Json{{"objects", {{{"type", "mesh"}, {"file", file}}}}}.dump();
}

// ---- symbolic links out of the folder, planted or swapped in ----

TEST_P(SceneFilesTest, PlantedSymbolicLinkOutIsRefusedEverywhere) {
  write(dir_.parent_path() / "tri.obj", kObj);
  write(dir_.parent_path() / "tri.bin", triangleBytes());
  fs::create_symlink("../tri.obj", dir_ / "in.obj");
  fs::create_symlink(dir_.parent_path() / "tri.bin", dir_ / "in.bin");  // absolute target
  fs::create_directory(dir_ / "models");
  fs::create_symlink("..", dir_ / "models" / "up");
  write(dir_ / "tri.bin", triangleBytes());

  EXPECT_CONTAINS(error(write(dir_ / "a.json", meshScene("in.obj"))),
                  "/objects/0/file: \"in.obj\" lies outside the scene's folder");
  EXPECT_CONTAINS(error(write(dir_ / "a.gltf", bufferGltf({"in.bin"}).dump())),
                  "buffers[0].uri \"in.bin\": outside the model's folder");
  // A glTF in a subfolder reads only inside its own folder, even through a link up.
  write(dir_ / "models" / "m.gltf", bufferGltf({"up/tri.bin"}).dump());
  EXPECT_CONTAINS(error(write(dir_ / "b.json", meshScene("models/m.gltf"))),
                  "buffers[0].uri \"up/tri.bin\": outside the model's folder");
  // --allow-outside-paths still reads them.
  EXPECT_EQ(error(dir_ / "a.json", {.allowOutsidePaths = true}), "(no error)");
  EXPECT_EQ(error(dir_ / "a.gltf", {.allowOutsidePaths = true}), "(no error)");
  EXPECT_EQ(error(dir_ / "b.json", {.allowOutsidePaths = true}), "(no error)");
}

// A folder of the path swapped for a link out between the scene's check and the read: the glTF
// that lies in models/ is read beneath the scene's folder, so a models/ that now leads out is
// refused.
TEST_P(SceneFilesTest, FolderSwappedForALinkOutIsRefused) {
  fs::create_directories(dir_.parent_path() / "elsewhere");
  write(dir_.parent_path() / "elsewhere" / "m.gltf", bufferGltf({"tri.bin"}).dump());
  write(dir_.parent_path() / "elsewhere" / "tri.bin", triangleBytes());
  fs::create_symlink("../elsewhere", dir_ / "models");
  SceneFiles files(dir_, false);
  std::string reason;
  EXPECT_EQ(files.probe(dir_, "models/m.gltf", reason), ReadFailure::Outside) << reason;
  EXPECT_EQ(files.read(dir_ / "models", "tri.bin").failure, ReadFailure::Outside);
  SceneFiles allowed(dir_, true);
  EXPECT_TRUE(allowed.read(dir_ / "models", "tri.bin").bytes);
}

// A thread swaps in.bin between a file inside and a link to a file outside while the main thread
// reads it: every read gives the inside bytes or a refusal, never the outside ones.
TEST_P(SceneFilesTest, SwappedSymbolicLinkNeverReadsOutside) {
  write(dir_.parent_path() / "secret.bin", "outside");
  const fs::path inside = write(dir_ / "inside.tmp", "inside");
  std::atomic<bool> stop{false};
  std::thread swapper([&] {
    const fs::path link = dir_ / "link.tmp", file = dir_ / "file.tmp";
    for (int i = 0; !stop; ++i) {
      std::error_code ec;
      if (i % 2 == 0) {
        fs::create_symlink(dir_.parent_path() / "secret.bin", link, ec);
        fs::rename(link, dir_ / "in.bin", ec);
      } else {
        fs::copy_file(inside, file, fs::copy_options::overwrite_existing, ec);
        fs::rename(file, dir_ / "in.bin", ec);
      }
    }
  });
  int insideReads = 0, refusals = 0, outsideReads = 0;
  // 4,000 reads, and on until both outcomes were seen (the swapper may be starved of CPU on a
  // loaded machine), for at most 30 s.
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < 4000 || ((insideReads == 0 || refusals == 0) &&
                               std::chrono::steady_clock::now() - start < std::chrono::seconds(30));
       ++i) {
    SceneFiles files(dir_, false);  // a fresh one: nothing held
    const rt::ReadResult r = files.read(dir_, "in.bin");
    if (!r.bytes) {
      ++refusals;
      continue;
    }
    const std::string got(r.bytes->begin(), r.bytes->end());
    if (got == "outside") ++outsideReads;
    if (got == "inside") ++insideReads;
  }
  stop = true;
  swapper.join();
  EXPECT_EQ(outsideReads, 0);
  EXPECT_GT(insideReads, 0);  // the swap really alternated: both outcomes were seen
  EXPECT_GT(refusals, 0);
}

// ---- loops, NUL bytes, URIs that are not files in the folder ----

TEST_P(SceneFilesTest, SymbolicLinkLoopIsReportedAsALoop) {
  fs::create_symlink("b.obj", dir_ / "a.obj");
  fs::create_symlink("a.obj", dir_ / "b.obj");
  const std::string json = error(write(dir_ / "s.json", meshScene("a.obj")));
  EXPECT_CONTAINS(json, "/objects/0/file: ");
  EXPECT_CONTAINS(json, "a loop of symbolic links");
  EXPECT_EQ(json.find("outside"), std::string::npos) << json;
  fs::create_symlink("loop.bin", dir_ / "loop.bin");
  const std::string gltf = error(write(dir_ / "l.gltf", bufferGltf({"loop.bin"}).dump()));
  EXPECT_CONTAINS(gltf, "buffers[0].uri \"loop.bin\": cannot read");
  EXPECT_CONTAINS(gltf, "a loop of symbolic links");
}

TEST_P(SceneFilesTest, NulInANameIsRefused) {
  write(dir_ / "tri.obj", kObj);
  write(dir_ / "tri.bin", triangleBytes());
  EXPECT_CONTAINS(error(write(dir_ / "s.json", meshScene(std::string("tri.obj\0.png", 12)))),
                  "/objects/0/file: \"tri.obj\\x00.png\" holds a NUL byte");
  EXPECT_CONTAINS(error(write(dir_ / "a.gltf", bufferGltf({"tri.bin%00.png"}).dump())),
                  "buffers[0].uri \"tri.bin\\x00.png\": holds a NUL byte");
  SceneFiles files(dir_, true);
  EXPECT_EQ(files.read(dir_, std::string("tri.bin\0x", 9)).reason, "the name holds a NUL byte");
}

TEST_P(SceneFilesTest, UrisWithASchemeAreRefusedAbsoluteOnesUnlessAllowed) {
  const fs::path bin = write(dir_ / "tri.bin", triangleBytes());
  for (const std::string& uri : {"file://" + bin.string(), std::string("http://example.com/t.bin"),
                                 std::string("https:t.bin"), std::string("c:t.bin")}) {
    const fs::path file = write(dir_ / "a.gltf", bufferGltf({uri}).dump());
    EXPECT_CONTAINS(error(file), "buffers[0].uri \"" + uri + "\": an external URI");
    EXPECT_CONTAINS(error(file, {.allowOutsidePaths = true}), "an external URI");
  }
  const fs::path absolute = write(dir_ / "b.gltf", bufferGltf({bin.string()}).dump());
  EXPECT_CONTAINS(error(absolute), "buffers[0].uri \"" + bin.string() +
                                       "\": an absolute path (rt render --allow-outside-paths");
  EXPECT_EQ(error(absolute, {.allowOutsidePaths = true}), "(no error)");
  // Images say their own place: images[1] after a good images[0].
  write(dir_ / "x.png", "not read as an image: no material uses it");
  const fs::path images = write(dir_ / "c.gltf", imageGltf({"x.png", "file:///x.png"}).dump());
  EXPECT_CONTAINS(error(images), "images[1].uri \"file:///x.png\": an external URI");
}

// Through the command line: exit status 2, the message naming the glTF path and the uri.
TEST_P(SceneFilesTest, RenderRefusesAnExternalUriWithStatusTwo) {
  const fs::path corpus = fs::path(RT_SOURCE_DIR) / "tests/fuzz/corpus/gltf";
  for (const char* name :
       {"uri-file-scheme.gltf", "uri-http.gltf", "uri-absolute.gltf", "uri-nul.gltf"}) {
    const fs::path log = dir_ / "log.txt";
    const std::string command = std::string(RT_BINARY) + " render " + (corpus / name).string() +
                                " --quiet --width 4 --height 4 -o " + (dir_ / "o.png").string() +
                                " 2>" + log.string();
    const int status = std::system(command.c_str());
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << name << " " << status;
    std::ifstream in(log);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_CONTAINS(text, std::string(name) + ": ");
    EXPECT_CONTAINS(text, std::string(name) == std::string("uri-http.gltf") ? "images[0].uri \""
                                                                            : "buffers[1].uri \"");
    EXPECT_FALSE(fs::exists(dir_ / "o.png"));
  }
}

// Control characters in a name reach the message escaped.
TEST_P(SceneFilesTest, NamesInMessagesAreEscaped) {
  const std::string message =
      error(write(dir_ / "a.gltf", bufferGltf({"\x1b]0;x\x07.bin"}).dump()));
  EXPECT_CONTAINS(message, "buffers[0].uri \"\\e]0;x\\a.bin\"");
  EXPECT_EQ(message.find('\x1b'), std::string::npos);
}

// ---- one read per file, shared; the budget ----

TEST_P(SceneFilesTest, ImagesNamingOneFileShareOneRead) {
  write(dir_ / "tri.bin", triangleBytes());
  const std::string png(20000, 'p');
  write(dir_ / "big.png", png);
  std::vector<std::string> uris(60, "big.png");
  const fs::path file = write(dir_ / "a.gltf", imageGltf(uris).dump());
  auto files = std::make_shared<SceneFiles>(dir_, false);
  std::vector<std::string> warnings;
  rt::loadGltf(file, warnings, {.files = {.scene = files}});
  // the glTF, its buffer and the image file once
  EXPECT_EQ(files->filesRead(), 3u);
  EXPECT_EQ(files->bytesCounted(), fs::file_size(file) + 36 + png.size());
}

TEST_P(SceneFilesTest, BuffersNamingOneFileShareOneRead) {
  write(dir_ / "tri.bin", triangleBytes());
  const fs::path file =
      write(dir_ / "a.gltf", bufferGltf(std::vector<std::string>(60, "tri.bin")).dump());
  auto files = std::make_shared<SceneFiles>(dir_, false);
  std::vector<std::string> warnings;
  EXPECT_EQ(rt::loadGltf(file, warnings, {.files = {.scene = files}}).triangleCount(), 1u);
  EXPECT_EQ(files->filesRead(), 2u);
  EXPECT_EQ(files->bytesCounted(), fs::file_size(file) + 36);
}

TEST_P(SceneFilesTest, SharedReferencesAreKeyedByWhatWasOpened) {
  write(dir_ / "a.bin", "bytes");
  fs::create_hard_link(dir_ / "a.bin", dir_ / "b.bin");
  fs::create_directory(dir_ / "sub");
  fs::create_symlink("../a.bin", dir_ / "sub" / "c.bin");
  SceneFiles files(dir_, false);
  const rt::ReadResult a = files.read(dir_, "a.bin"), b = files.read(dir_, "b.bin"),
                       c = files.read(dir_, "sub/c.bin");
  ASSERT_TRUE(a.bytes && b.bytes && c.bytes) << a.reason << b.reason << c.reason;
  EXPECT_EQ(a.bytes.get(), b.bytes.get());
  EXPECT_EQ(a.bytes.get(), c.bytes.get());
  EXPECT_EQ(files.filesRead(), 1u);
  EXPECT_EQ(files.bytesCounted(), 5u);
}

TEST_P(SceneFilesTest, TheScenesBudgetIsCountedAndNamed) {
  write(dir_ / "tri.bin", triangleBytes());
  auto files = std::make_shared<SceneFiles>(dir_, false);
  std::string reason;
  ASSERT_TRUE(files->charge(rt::kMaxSceneFileBytes - 100, reason));
  // The glTF (about 400 bytes) no longer fits.
  const fs::path file = write(dir_ / "a.gltf", bufferGltf({"tri.bin"}).dump());
  std::vector<std::string> warnings;
  try {
    rt::loadGltf(file, warnings, {.files = {.scene = files}});
    ADD_FAILURE() << "loaded over the budget";
  } catch (const rt::InputError& e) {
    EXPECT_CONTAINS(e.what(), file.string() + ": cannot open: the scene's files would come to");
    EXPECT_CONTAINS(e.what(), "over the 4 GiB a scene may read");
  }
  // A file read once the budget is spent is refused.
  SceneFiles fresh(dir_, false);
  ASSERT_TRUE(fresh.charge(rt::kMaxSceneFileBytes, reason));
  EXPECT_FALSE(fresh.charge(1, reason));
  EXPECT_FALSE(fresh.read(dir_, "tri.bin").bytes);
}

INSTANTIATE_TEST_SUITE_P(Openat2AndFallback, SceneFilesTest, ::testing::Bool(),
                         [](const auto& info) { return info.param ? "openat2" : "realpath"; });

// ---- OBJ faces of any size ----

// A regular n-gon in the plane z = 0 as an OBJ face (after one triangle and before a quad, so the
// faces around it keep their vertices).
std::string polygonObj(int n) {
  std::string text = "v 0 0 1\nv 1 0 1\nv 0 1 1\nf 1 2 3\n";
  for (int i = 0; i < n; ++i)
    text += "v " + std::to_string(std::cos(2 * M_PI * i / n)) + " " +
            std::to_string(std::sin(2 * M_PI * i / n)) + " 0\n";
  text += "f";
  for (int i = 0; i < n;
       ++i) {  // appended in two steps: GCC 12 misreads " " + to_string (-Wrestrict)
    text += ' ';
    text += std::to_string(4 + i);
  }
  text += "\nv 0 0 2\nv 1 0 2\nv 1 1 2\nv 0 1 2\n";
  const int q = 4 + n;
  text += "f " + std::to_string(q) + " " + std::to_string(q + 1) + " " + std::to_string(q + 2) +
          " " + std::to_string(q + 3) + "\n";
  return text;
}

TEST(ObjLargeFaces, FacesOverTwoHundredFiftyFiveVerticesAreSplitAsFans) {
  for (const int n : {255, 256, 257, 300, 511, 512, 1000}) {
    std::string text = polygonObj(n);
    std::vector<unsigned char> bytes(text.begin(), text.end());
    std::vector<std::string> warnings;
    const rt::TriangleMesh mesh = rt::parseObj(bytes, "big.obj", warnings);
    ASSERT_EQ(mesh.triangles.size(), size_t(1 + (n - 2) + 2)) << n;
    EXPECT_EQ(mesh.triangles[0], glm::uvec3(0, 1, 2));
    // The fan of the n-gon: (v0, vk, vk+1), as for smaller polygons.
    for (int k = 1; k + 1 < n; ++k)
      EXPECT_EQ(mesh.triangles[size_t(k)], glm::uvec3(3, 3 + k, 4 + k)) << n << " " << k;
    // The quad after it keeps its own four vertices.
    const uint32_t q = uint32_t(3 + n);
    for (size_t t = mesh.triangles.size() - 2; t < mesh.triangles.size(); ++t)
      for (int c = 0; c < 3; ++c) EXPECT_GE(mesh.triangles[t][c], q) << n;
    EXPECT_TRUE(warnings.empty());
  }
}

TEST(ObjLargeFaces, AnIndexOutOfRangeInALargeFaceIsNamed) {
  std::string text = polygonObj(300);
  text.insert(text.find("\nv 0 0 2"), " 9999");
  std::vector<unsigned char> bytes(text.begin(), text.end());
  std::vector<std::string> warnings;
  try {
    rt::parseObj(bytes, "big.obj", warnings);
    ADD_FAILURE() << "accepted";
  } catch (const rt::InputError& e) {
    EXPECT_CONTAINS(e.what(), "big.obj: unnamed shape, face 2: vertex index 9999 out of range");
  }
}

}  // namespace
