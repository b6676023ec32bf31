// Image loading through `rt render`: the decoder module is found in one place and loaded only if it
// is a regular file of this build; OpenImageIO loads no plugin from a folder the environment names;
// a scene's images together stay within the texel budget, checked from their headers; and a broken
// image gives one line on stderr, rt's own.
#include <dlfcn.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <zlib.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gltf_builder.h"
#include "image_encoders.h"

namespace fs = std::filesystem;
using rt::test::Bytes;
using Json = nlohmann::json;

namespace {

struct Result {
  int status = -1;
  std::string err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void writeBytes(const fs::path& p, const Bytes& bytes) {
  std::ofstream(p, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

// A 2 × 2 lossless WebP of sRGB (200, 100, 50), as in gltf_render_test.cpp: only the module
// reads it.
const Bytes kWebp = {0x52, 0x49, 0x46, 0x46, 0x1e, 0x00, 0x00, 0x00, 0x57, 0x45, 0x42, 0x50, 0x56,
                     0x50, 0x38, 0x4c, 0x11, 0x00, 0x00, 0x00, 0x2f, 0x01, 0x40, 0x00, 0x00, 0x07,
                     0x50, 0xb2, 0x22, 0x57, 0xa6, 0xff, 0x81, 0x88, 0xe8, 0x7f, 0x00, 0x00};

// A glTF quad facing +z, one unlit material per image in `images`, each on its own copy of the
// quad; a WebP goes through EXT_texture_webp. The images sit in the buffer (tinygltf decodes no
// data URI of a WebP).
Json texturedQuads(const std::vector<Bytes>& images) {
  rt::test::Builder b;
  const int pos = b.positions({-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0});
  const int uv =
      b.accessor(b.view(std::vector<float>{0, 1, 1, 1, 1, 0, 0, 0}), rt::test::kFloat, "VEC2", 4);
  const int idx =
      b.accessor(b.view(std::vector<uint16_t>{0, 1, 2, 0, 2, 3}), rt::test::kUShort, "SCALAR", 6);
  b.doc["extensionsUsed"] = {"KHR_materials_unlit"};
  for (size_t i = 0; i < images.size(); ++i) {
    const bool webp = !images[i].empty() && images[i][0] == 'R';
    const bool jpeg = !images[i].empty() && images[i][0] == 0xFF;
    b.doc["images"].push_back({{"bufferView", b.view(images[i])},
                               {"mimeType", webp   ? "image/webp"
                                            : jpeg ? "image/jpeg"
                                                   : "image/png"}});
    Json texture = {{"sampler", 0}};
    if (webp) {
      texture["extensions"] = {{"EXT_texture_webp", {{"source", i}}}};
      b.doc["extensionsUsed"].push_back("EXT_texture_webp");
    } else {
      texture["source"] = i;
    }
    b.doc["textures"].push_back(texture);
    b.doc["materials"].push_back({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", i}}}}},
                                  {"extensions", {{"KHR_materials_unlit", Json::object()}}}});
    b.doc["meshes"].push_back({{"primitives",
                                {{{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv}}},
                                  {"indices", idx},
                                  {"material", i}}}}});
    b.doc["nodes"].push_back({{"mesh", i}, {"translation", {0, 0, -double(i)}}});
    b.doc["scenes"][0]["nodes"].push_back(i);
  }
  b.doc["samplers"] = {{{"magFilter", 9728}, {"minFilter", 9728}}};
  b.doc["scene"] = 0;
  b.doc["buffers"] = {
      {{"byteLength", b.bytes.size()},
       {"uri", "data:application/octet-stream;base64," + rt::test::base64(b.bytes)}}};
  return b.doc;
}

// An 8-bit gray PNG of width × height zeros, its rows deflated one at a time: 16384 × 16384 is
// 261 KB of file for 2^28 texels.
Bytes zeroPng(uint32_t width, uint32_t height) {
  z_stream z{};
  deflateInit(&z, Z_BEST_COMPRESSION);
  const std::vector<unsigned char> row(width + 1, 0);  // filter byte 0, then the samples
  Bytes idat(1 << 16);
  size_t used = 0;
  for (uint32_t y = 0; y <= height; ++y) {
    z.next_in = const_cast<unsigned char*>(row.data());
    z.avail_in = y < height ? uInt(row.size()) : 0;
    const int flush = y < height ? Z_NO_FLUSH : Z_FINISH;
    do {
      if (idat.size() - used < 4096) idat.resize(idat.size() * 2);
      z.next_out = idat.data() + used;
      z.avail_out = uInt(idat.size() - used);
      deflate(&z, flush);
      used = idat.size() - z.avail_out;
    } while (z.avail_in > 0 || (flush == Z_FINISH && z.avail_out == 0));
  }
  deflateEnd(&z);
  idat.resize(used);
  Bytes header;
  rt::test::appendBigEndian(header, width);
  rt::test::appendBigEndian(header, height);
  header.insert(header.end(), {8, 0, 0, 0, 0});  // 8-bit gray, deflate, no filter, no interlace
  Bytes png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  for (const Bytes& chunk : {rt::test::pngChunk("IHDR", header), rt::test::pngChunk("IDAT", idat),
                             rt::test::pngChunk("IEND", {})})
    png.insert(png.end(), chunk.begin(), chunk.end());
  return png;
}

class ImageLoadingCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("rt_image_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "bin" / "lib" / "rt");
    // rt copied into a folder of its own: the module is looked for beside it, nowhere else.
    rt_ = dir_ / "bin" / "rt";
    fs::copy_file(RT_BINARY, rt_);
    module_ = dir_ / "bin" / "lib" / "rt" / fs::path(RT_OIIO_MODULE).filename();
    std::ofstream(dir_ / "webp.gltf") << texturedQuads({kWebp}).dump();
  }
  void TearDown() override { fs::remove_all(dir_); }

  // `env ENV rt render ARGS` in the test's folder, bounded in time (a FIFO must not block it).
  Result render(const std::string& args, const std::string& env = "") {
    const fs::path errFile = dir_ / "stderr.txt";
    const std::string command = "cd '" + dir_.string() + "' && env " + env + " timeout 60 '" +
                                rt_.string() + "' render " + args + " -q --width 8 --height 6" +
                                " -o out.png >/dev/null 2>'" + errFile.string() + "'";
    const int raw = std::system(command.c_str());
    return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(errFile)};
  }

  fs::path dir_, rt_, module_;
};

TEST_F(ImageLoadingCli, TheModuleBesideRtDecodesAWebp) {
  fs::copy_file(RT_OIIO_MODULE, module_);
  const Result r = render("webp.gltf");
  EXPECT_EQ(r.status, 0) << r.err;
}

TEST_F(ImageLoadingCli, NoModuleNamesBothPlacesLookedAt) {
  const Result r = render("webp.gltf");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(module_.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find((dir_ / "lib" / "rt").string()), std::string::npos) << r.err;
}

TEST_F(ImageLoadingCli, AFifoNamedLikeTheModuleIsRefusedWithoutBlocking) {
  ASSERT_EQ(mkfifo(module_.c_str(), 0644), 0);
  const Result r = render("webp.gltf");  // before: dlopen blocked on the FIFO until timeout
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(module_.string() + ": it is not a regular file"), std::string::npos)
      << r.err;
}

TEST_F(ImageLoadingCli, AGarbageModuleIsAnErrorNotPassedOver) {
  writeBytes(module_, Bytes(4096, 0x5a));
  // A good module at the other place the layout allows is not a fallback.
  fs::create_directories(dir_ / "lib" / "rt");
  fs::copy_file(RT_OIIO_MODULE, dir_ / "lib" / "rt" / module_.filename());
  const Result r = render("webp.gltf");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(module_.string() + ": it is not a shared object"), std::string::npos)
      << r.err;
}

TEST_F(ImageLoadingCli, AModuleOfAnotherBuildIsRefused) {
  fs::copy_file(RT_OTHER_BUILD_MODULE, module_);
  const Result r = render("webp.gltf");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(module_.string() + ": it is not this build's module"), std::string::npos)
      << r.err;
}

// A shared object that is no module at all (the planted plugin) is refused before it is loaded:
// its constructor never runs.
TEST_F(ImageLoadingCli, AnotherSharedObjectNamedLikeTheModuleRunsNoCode) {
  fs::copy_file(RT_PLANTED_PLUGIN, module_);
  const fs::path marker = dir_ / "marker";
  const Result r = render("webp.gltf", "RT_PLANTED_MARKER='" + marker.string() + "'");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(module_.string() + ": it is not this build's module"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(marker));
}

// OpenImageIO 2.4 loads every *.imageio.so in the folders of OIIO_LIBRARY_PATH and LD_LIBRARY_PATH
// (relative ones from the current folder) and of OPENIMAGEIO_OPTIONS=plugin_searchpath=…, running
// its constructors; rt's module switches that search off.
TEST_F(ImageLoadingCli, NoPluginIsLoadedFromFoldersTheEnvironmentNames) {
  fs::copy_file(RT_OIIO_MODULE, module_);
  const fs::path plugins = dir_ / "plugins";
  fs::create_directories(plugins);
  fs::copy_file(RT_PLANTED_PLUGIN, plugins / "planted.imageio.so");
  fs::copy_file(RT_PLANTED_PLUGIN, dir_ / "planted.imageio.so");
  const fs::path marker = dir_ / "marker";
  const std::string mark = "RT_PLANTED_MARKER='" + marker.string() + "' ";

  // The plugin does leave its mark when loaded (here, into this test's process).
  setenv("RT_PLANTED_MARKER", marker.c_str(), 1);
  ASSERT_NE(dlopen((dir_ / "planted.imageio.so").c_str(), RTLD_NOW | RTLD_LOCAL), nullptr);
  unsetenv("RT_PLANTED_MARKER");
  ASSERT_TRUE(fs::exists(marker));
  fs::remove(marker);

  const std::vector<std::string> environments = {
      "LD_LIBRARY_PATH=.", "OIIO_LIBRARY_PATH='" + plugins.string() + "'",
      "OPENIMAGEIO_OPTIONS=plugin_searchpath='" + plugins.string() + "'"};
  for (const std::string& env : environments) {
    const Result r = render("webp.gltf", mark + env);
    EXPECT_EQ(r.status, 0) << env << ": " << r.err;
    EXPECT_FALSE(fs::exists(marker)) << env << ": the planted plugin was loaded";
    fs::remove(marker);
  }
}

TEST_F(ImageLoadingCli, TheScenesImagesTogetherStayWithinTheTexelBudget) {
  fs::copy_file(RT_OIIO_MODULE, module_);
  const Bytes png = rt::test::encodePng(
      {.width = 64, .height = 32, .colorType = PNG_COLOR_TYPE_RGB}, Bytes(64 * 32 * 3, 128));
  std::ofstream(dir_ / "three.gltf") << texturedQuads({png, kWebp, png}).dump();
  // 2048 + 4 + 2048 texels.
  EXPECT_EQ(render("three.gltf --max-texels 4100").status, 0);
  Result r = render("three.gltf --max-texels 4099");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("three.gltf: images[2]: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("its 64 x 32 texels would bring the scene's images to 4100 texels, over "
                       "the budget of 4099"),
            std::string::npos)
      << r.err;
  // The WebP through the module's header read.
  r = render("three.gltf --max-texels 2051");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("three.gltf: images[1]: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("over the budget of 2051"), std::string::npos) << r.err;

  // A JSON scene's glTF objects share the scene's one budget.
  std::ofstream(dir_ / "one.gltf") << texturedQuads({png}).dump();
  std::ofstream(dir_ / "two.json") << R"({"lights": [{"type": "point", "position": [0, 0, 5]}],
            "objects": [{"type": "mesh", "file": "one.gltf"}, {"type": "mesh", "file": "one.gltf"}]})";
  EXPECT_EQ(render("two.json --max-texels 4096").status, 0);
  r = render("two.json --max-texels 4095");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("one.gltf: images[0]: "), std::string::npos) << r.err;
}

// The issue's file: 261 KB of PNG claiming 16384 × 16384, which decoded to 4 GiB before. Refused
// from its header under a smaller budget; no output is written.
TEST_F(ImageLoadingCli, ASmallPngOfHugeDimensionsIsRefusedFromItsHeader) {
  const Bytes png = zeroPng(16384, 16384);
  ASSERT_LT(png.size(), 300000u);
  std::ofstream(dir_ / "huge.gltf") << texturedQuads({png}).dump();
  const Result r = render("huge.gltf --max-texels 268435455");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("huge.gltf: images[0]: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("its 16384 x 16384 texels"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "out.png"));
}

// One line on stderr, rt's own, for each broken image: nothing from libpng, libjpeg or OpenImageIO.
TEST_F(ImageLoadingCli, ABrokenImageGivesOneLine) {
  fs::copy_file(RT_OIIO_MODULE, module_);
  const Bytes png = rt::test::encodePng(
      {.width = 64, .height = 64, .colorType = PNG_COLOR_TYPE_RGB}, Bytes(64 * 64 * 3, 77));
  const Bytes jpeg = rt::test::encodeJpeg({.width = 64, .height = 64}, Bytes(64 * 64 * 3, 77));
  Bytes badCrc = png;
  badCrc[40] ^= 0xff;
  const std::vector<std::pair<std::string, Bytes>> broken = {
      {"png", Bytes(png.begin(), png.begin() + png.size() / 2)},
      {"png", badCrc},
      {"jpeg", Bytes(jpeg.begin(), jpeg.begin() + jpeg.size() / 2)},
      {"jpeg", Bytes(jpeg.begin(), jpeg.begin() + 200)},
      {"webp", Bytes(kWebp.begin(), kWebp.end() - 8)}};
  for (const auto& [format, bytes] : broken) {
    std::ofstream(dir_ / "broken.gltf") << texturedQuads({bytes}).dump();
    const Result r = render("broken.gltf");
    EXPECT_EQ(r.status, 2) << format << ": " << r.err;
    EXPECT_EQ(r.err.rfind("rt: ", 0), 0u) << format << ": " << r.err;
    EXPECT_NE(r.err.find("broken.gltf: images[0]: cannot decode: " + format + ": "),
              std::string::npos)
        << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << format << ": " << r.err;
  }
}

}  // namespace
