// The input stage's own PNG and JPEG decoders against the OpenImageIO module they replace: every
// image is decoded both ways and the texels must be bit-identical (raw, and sRGB-decoded as glTF
// colour textures are). Synthetic images cover every PNG colour type and bit depth, palettes with
// and without tRNS, Adam7, 16 bits, ancillary chunks, and JPEGs gray, YCbCr at every common
// subsampling, RGB, CMYK and YCCK, baseline, progressive, arithmetic-coded and with restarts;
// then every PNG and JPEG in ../shared/scenes-ext, loose or inside a GLB. Hostile input after.
#include <dlfcn.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "gltf_loader.h"
#include "image_decoder.h"
#include "image_encoders.h"
#include "modules/oiio_image_decoder.h"
#include "texture_sampling.h"

namespace fs = std::filesystem;
using rt::TextureImage;
using rt::test::Bytes;
using rt::test::JpegSpec;
using rt::test::PngSpec;

namespace {

// The module's decode function, opened once (the path CMake built it at).
rt_decode_image_fn moduleDecode() {
  static rt_decode_image_fn decode = [] {
    void* handle = dlopen(RT_OIIO_MODULE, RTLD_NOW | RTLD_LOCAL);
    return handle ? reinterpret_cast<rt_decode_image_fn>(dlsym(handle, RT_IMAGE_DECODER_SYMBOL))
                  : nullptr;
  }();
  return decode;
}

float* allocate(void* context, int width, int height) noexcept {
  auto& image = *static_cast<TextureImage*>(context);
  image.width = width;
  image.height = height;
  image.texels.resize(size_t(width) * size_t(height));
  return reinterpret_cast<float*>(image.texels.data());
}

// The module's texels as it returns them (before decodeImage's finishing), or nullopt.
std::optional<TextureImage> decodeByModule(const Bytes& bytes, const char* hint,
                                           std::string& error) {
  TextureImage image;
  char message[1024] = "";
  if (moduleDecode()(bytes.data(), bytes.size(), hint, allocate, &image, message, sizeof message) !=
      0) {
    error = message;
    return std::nullopt;
  }
  return image;
}

struct Tally {
  size_t images = 0;
  size_t texels = 0;
};
Tally tally;

// Both paths agree on bytes: the same size and every float bit for bit, raw (decodeImage
// without sRGB, whose clamp to [0, 1] changes no 8- or 16-bit value) and with sRGB decoding
// (the module's texels through srgbToLinear, as decodeImage finishes them).
::testing::AssertionResult sameTexels(const Bytes& bytes, const std::string& name) {
  const char* hint = name.find(".jp") != std::string::npos ? ".jpg" : ".png";
  std::string moduleError, nativeError;
  const std::optional<TextureImage> reference = decodeByModule(bytes, hint, moduleError);
  if (!reference) return ::testing::AssertionFailure() << name << ": module: " << moduleError;
  for (const bool srgb : {false, true}) {
    const std::optional<TextureImage> native = rt::decodeImage(bytes, hint, srgb, nativeError);
    if (!native) return ::testing::AssertionFailure() << name << ": native: " << nativeError;
    if (native->width != reference->width || native->height != reference->height)
      return ::testing::AssertionFailure()
             << name << ": " << native->width << " x " << native->height << " natively, "
             << reference->width << " x " << reference->height << " by the module";
    for (size_t i = 0; i < native->texels.size(); ++i) {
      glm::vec4 expected = reference->texels[i];
      if (srgb)
        for (int c = 0; c < 3; ++c) expected[c] = rt::srgbToLinear(expected[c]);
      for (int c = 0; c < 4; ++c)
        if (std::bit_cast<uint32_t>(native->texels[i][c]) != std::bit_cast<uint32_t>(expected[c]))
          return ::testing::AssertionFailure()
                 << name << (srgb ? " (sRGB)" : "") << ": texel " << i % size_t(native->width)
                 << ", " << i / size_t(native->width) << " channel " << c << ": "
                 << native->texels[i][c] << " natively, " << expected[c] << " by the module";
    }
  }
  ++tally.images;
  tally.texels += reference->texels.size();
  return ::testing::AssertionSuccess();
}

class DecoderPaths : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!moduleDecode()) GTEST_SKIP() << "cannot open the module " RT_OIIO_MODULE;
    tally = {};
  }
  void TearDown() override {
    std::cout << "  compared " << tally.images << " images, " << tally.texels
              << " texels, each raw and sRGB-decoded\n";
    RecordProperty("images", int(tally.images));
    RecordProperty("texels", int(tally.texels));
  }
};

Bytes randomBytes(size_t size, uint32_t seed) {
  std::mt19937 random(seed);
  Bytes out(size);
  for (unsigned char& b : out) b = uint8_t(random());
  return out;
}

// Noise over a gradient: smooth regions and edges, every sample value likely.
Bytes texture(int width, int height, int channels, uint32_t seed) {
  std::mt19937 random(seed);
  Bytes out(size_t(width) * size_t(height) * size_t(channels));
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < channels; ++c) {
        const int smooth =
            (x * 255 / std::max(width - 1, 1) + y * 97 / std::max(height, 1) + c * 60) % 256;
        const int noise = int(random() % 64) - 32;
        out[(size_t(y) * size_t(width) + size_t(x)) * size_t(channels) + size_t(c)] = uint8_t(
            std::clamp(smooth + ((x / 8 + y / 8) % 3 == 0 ? noise * 4 : noise / 4), 0, 255));
      }
  return out;
}

const char* colorTypeName(int colorType) {
  switch (colorType) {
    case PNG_COLOR_TYPE_GRAY: return "gray";
    case PNG_COLOR_TYPE_GRAY_ALPHA: return "gray+alpha";
    case PNG_COLOR_TYPE_RGB: return "rgb";
    case PNG_COLOR_TYPE_RGB_ALPHA: return "rgba";
    default: return "palette";
  }
}

std::vector<png_color> palette(int entries, uint32_t seed) {
  std::mt19937 random(seed);
  std::vector<png_color> out(static_cast<size_t>(entries));
  for (png_color& c : out) c = {uint8_t(random()), uint8_t(random()), uint8_t(random())};
  return out;
}

}  // namespace

TEST_F(DecoderPaths, EveryPngColourTypeAndBitDepth) {
  const std::vector<std::pair<int, std::vector<int>>> kinds = {
      {PNG_COLOR_TYPE_GRAY, {1, 2, 4, 8, 16}},
      {PNG_COLOR_TYPE_GRAY_ALPHA, {8, 16}},
      {PNG_COLOR_TYPE_RGB, {8, 16}},
      {PNG_COLOR_TYPE_RGB_ALPHA, {8, 16}},
      {PNG_COLOR_TYPE_PALETTE, {1, 2, 4, 8}}};
  uint32_t seed = 1;
  for (const auto& [colorType, depths] : kinds)
    for (const int depth : depths)
      for (const bool interlaced : {false, true})
        for (const auto& [w, h] : std::vector<std::pair<int, int>>{{1, 1}, {37, 23}, {64, 9}}) {
          PngSpec spec{.width = w,
                       .height = h,
                       .colorType = colorType,
                       .bitDepth = depth,
                       .interlaced = interlaced};
          if (colorType == PNG_COLOR_TYPE_PALETTE) spec.palette = palette(1 << depth, seed);
          const Bytes rows = randomBytes(rt::test::pngRowBytes(spec) * size_t(h), ++seed);
          const std::string name = std::string(colorTypeName(colorType)) + " " +
                                   std::to_string(depth) + "-bit " + std::to_string(w) + "x" +
                                   std::to_string(h) + (interlaced ? " adam7" : "") + ".png";
          const Bytes png = rt::test::encodePng(spec, rows);
          ASSERT_FALSE(png.empty()) << name;
          EXPECT_TRUE(sameTexels(png, name));
        }
}

TEST_F(DecoderPaths, PngTransparencyAndPalettes) {
  uint32_t seed = 100;
  for (const bool interlaced : {false, true}) {
    // A palette shorter than the index range (indices past it read as black), tRNS shorter
    // than the palette (the rest opaque), and a full one.
    for (const auto& [depth, entries, alphas] : std::vector<std::tuple<int, int, int>>{
             {8, 256, 0}, {8, 256, 256}, {8, 200, 17}, {4, 16, 5}, {2, 3, 2}, {1, 2, 1}}) {
      PngSpec spec{.width = 31,
                   .height = 17,
                   .colorType = PNG_COLOR_TYPE_PALETTE,
                   .bitDepth = depth,
                   .interlaced = interlaced};
      spec.palette = palette(entries, ++seed);
      const Bytes alpha = randomBytes(size_t(alphas), ++seed);
      spec.paletteAlpha.assign(alpha.begin(), alpha.end());
      Bytes rows = randomBytes(rt::test::pngRowBytes(spec) * 17, ++seed);
      if (depth == 8)
        for (unsigned char& index : rows) index = uint8_t(index % entries);
      const std::string name = "palette " + std::to_string(depth) + "-bit, " +
                               std::to_string(entries) + " entries, " + std::to_string(alphas) +
                               " alphas" + (interlaced ? " adam7" : "") + ".png";
      EXPECT_TRUE(sameTexels(rt::test::encodePng(spec, rows), name));
    }
    // tRNS of gray and RGB images: one colour transparent, at every depth. The transparent
    // value is one that occurs.
    for (const auto& [colorType, depth] :
         std::vector<std::pair<int, int>>{{PNG_COLOR_TYPE_GRAY, 1},
                                          {PNG_COLOR_TYPE_GRAY, 2},
                                          {PNG_COLOR_TYPE_GRAY, 4},
                                          {PNG_COLOR_TYPE_GRAY, 8},
                                          {PNG_COLOR_TYPE_GRAY, 16},
                                          {PNG_COLOR_TYPE_RGB, 8},
                                          {PNG_COLOR_TYPE_RGB, 16}}) {
      PngSpec spec{.width = 20,
                   .height = 11,
                   .colorType = colorType,
                   .bitDepth = depth,
                   .interlaced = interlaced};
      Bytes rows = randomBytes(rt::test::pngRowBytes(spec) * 11, ++seed);
      if (depth >= 8)  // few distinct values, so that the transparent one occurs often
        for (unsigned char& b : rows) b &= 0x03;
      png_color_16 t{};
      if (colorType == PNG_COLOR_TYPE_GRAY)
        t.gray = depth >= 8 ? (depth == 16 ? uint16_t(rows[0] << 8 | rows[1]) : rows[0])
                            : uint16_t(rows[0] >> (8 - depth));
      else if (depth == 8)
        t.red = rows[0], t.green = rows[1], t.blue = rows[2];
      else
        t.red = uint16_t(rows[0] << 8 | rows[1]), t.green = uint16_t(rows[2] << 8 | rows[3]),
        t.blue = uint16_t(rows[4] << 8 | rows[5]);
      spec.transparent = t;
      const std::string name = std::string(colorTypeName(colorType)) + " " + std::to_string(depth) +
                               "-bit tRNS" + (interlaced ? " adam7" : "") + ".png";
      EXPECT_TRUE(sameTexels(rt::test::encodePng(spec, rows), name));
    }
  }
}

// gAMA, sRGB and sBIT are read as metadata by both (no gamma applied), and an iCCP chunk that
// does not inflate is ignored by both.
TEST_F(DecoderPaths, PngColourChunksChangeNoTexel) {
  PngSpec spec{.width = 40, .height = 30, .colorType = PNG_COLOR_TYPE_RGB_ALPHA, .bitDepth = 8};
  const Bytes rows = texture(40, 30, 4, 7);
  for (const double gamma : {0.45455, 1.0, 1.0 / 1.8}) {
    spec.gamma = gamma;
    EXPECT_TRUE(
        sameTexels(rt::test::encodePng(spec, rows), "gAMA " + std::to_string(gamma) + ".png"));
  }
  spec.gamma.reset();
  spec.srgbChunk = true;
  EXPECT_TRUE(sameTexels(rt::test::encodePng(spec, rows), "sRGB chunk.png"));
  spec.srgbChunk = false;
  spec.significantBits = png_color_8{5, 6, 5, 0, 4};
  EXPECT_TRUE(sameTexels(rt::test::encodePng(spec, rows), "sBIT 5-6-5-4.png"));
  spec.significantBits.reset();
  Bytes iccp = {'p', 'r', 'o', 'f', 'i', 'l', 'e', 0, 0};
  const Bytes junk = randomBytes(64, 9);
  iccp.insert(iccp.end(), junk.begin(), junk.end());
  EXPECT_TRUE(sameTexels(rt::test::withChunkAfterHeader(rt::test::encodePng(spec, rows),
                                                        rt::test::pngChunk("iCCP", iccp)),
                         "iCCP that does not inflate.png"));
}

// All 256 8-bit values and all 65536 16-bit values, in gray and as alpha.
TEST_F(DecoderPaths, EverySampleValue) {
  Bytes ramp8(256 * 2);
  for (int c = 0; c < 256; ++c) ramp8[2 * size_t(c)] = ramp8[2 * size_t(c) + 1] = uint8_t(c);
  EXPECT_TRUE(
      sameTexels(rt::test::encodePng(
                     {.width = 256, .height = 1, .colorType = PNG_COLOR_TYPE_GRAY_ALPHA}, ramp8),
                 "every 8-bit value.png"));
  Bytes ramp16(65536 * 4);
  for (size_t c = 0; c < 65536; ++c) {
    ramp16[4 * c] = ramp16[4 * c + 2] = uint8_t(c >> 8);
    ramp16[4 * c + 1] = ramp16[4 * c + 3] = uint8_t(c);
  }
  EXPECT_TRUE(sameTexels(
      rt::test::encodePng(
          {.width = 256, .height = 256, .colorType = PNG_COLOR_TYPE_GRAY_ALPHA, .bitDepth = 16},
          ramp16),
      "every 16-bit value.png"));
}

TEST_F(DecoderPaths, JpegColourSpacesSubsamplingAndCoding) {
  struct Case {
    std::string name;
    JpegSpec spec;
  };
  const std::vector<Case> cases = {
      {"gray baseline", {.input = JCS_GRAYSCALE}},
      {"gray progressive", {.input = JCS_GRAYSCALE, .progressive = true}},
      {"ycbcr 4:2:0 baseline", {}},
      {"ycbcr 4:2:0 progressive", {.progressive = true}},
      {"ycbcr 4:2:2", {.hSampling = 2, .vSampling = 1}},
      {"ycbcr 4:4:0", {.hSampling = 1, .vSampling = 2}},
      {"ycbcr 4:1:1", {.hSampling = 4, .vSampling = 1}},
      {"ycbcr 4:4:4 baseline", {.hSampling = 1, .vSampling = 1}},
      {"ycbcr 4:4:4 progressive", {.progressive = true, .hSampling = 1, .vSampling = 1}},
      {"ycbcr 4:2:0 quality 100 optimized", {.quality = 100, .optimize = true}},
      {"ycbcr 4:2:0 quality 20", {.quality = 20}},
      {"ycbcr 4:2:0 restarts", {.restartRows = 1}},
      {"ycbcr 4:2:0 arithmetic", {.arithmetic = true}},
      {"ycbcr 4:2:0 progressive arithmetic", {.progressive = true, .arithmetic = true}},
      {"rgb stored as rgb", {.stored = JCS_RGB, .hSampling = 1, .vSampling = 1}},
      {"cmyk", {.input = JCS_CMYK, .hSampling = 1, .vSampling = 1}},
      {"cmyk progressive",
       {.input = JCS_CMYK, .progressive = true, .hSampling = 1, .vSampling = 1}},
      {"ycck", {.input = JCS_CMYK, .stored = JCS_YCCK}},
      {"ycck 4:4:4", {.input = JCS_CMYK, .stored = JCS_YCCK, .hSampling = 1, .vSampling = 1}},
  };
  uint32_t seed = 500;
  for (const Case& c : cases)
    for (const auto& [w, h] : std::vector<std::pair<int, int>>{{1, 1}, {37, 23}, {128, 96}}) {
      JpegSpec spec = c.spec;
      spec.width = w;
      spec.height = h;
      const Bytes samples = texture(w, h, rt::test::jpegChannels(spec.input), ++seed);
      const Bytes jpeg = rt::test::encodeJpeg(spec, samples);
      const std::string name = c.name + " " + std::to_string(w) + "x" + std::to_string(h) + ".jpg";
      if (jpeg.empty() && spec.arithmetic) {
        std::cout << "  " << name << ": this libjpeg does not write arithmetic coding\n";
        continue;
      }
      ASSERT_FALSE(jpeg.empty()) << name;
      EXPECT_TRUE(sameTexels(jpeg, name));
    }
}

// Every PNG and JPEG in the shared scene collection: loose files, and the images GLBs hold.
TEST_F(DecoderPaths, EveryImageInTheSharedScenes) {
  const fs::path root = "../shared/scenes-ext";
  if (!fs::is_directory(root))
    GTEST_SKIP() << root << " is absent (the shared scene collection beside the project)";
  const auto read = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return Bytes(std::istreambuf_iterator<char>(in), {});
  };
  size_t files = 0;
  std::vector<fs::path> paths;
  for (const auto& entry : fs::recursive_directory_iterator(root))
    if (entry.is_regular_file()) paths.push_back(entry.path());
  std::sort(paths.begin(), paths.end());
  for (const fs::path& path : paths) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") {
      ++files;
      EXPECT_TRUE(sameTexels(read(path), path.string()));
    } else if (ext == ".glb") {
      const Bytes glb = read(path);
      ASSERT_GE(glb.size(), 20u) << path;
      uint32_t jsonLength = 0;
      std::memcpy(&jsonLength, glb.data() + 12, 4);
      const auto json = nlohmann::json::parse(glb.begin() + 20, glb.begin() + 20 + jsonLength);
      const size_t bin = 20 + size_t(jsonLength) + 8;
      if (!json.contains("images")) continue;
      for (size_t i = 0; i < json["images"].size(); ++i) {
        const auto& image = json["images"][i];
        if (!image.contains("bufferView")) continue;
        const auto& view = json["bufferViews"][image["bufferView"].get<size_t>()];
        const size_t offset = bin + view.value("byteOffset", size_t(0));
        const Bytes bytes(glb.begin() + long(offset),
                          glb.begin() + long(offset + view["byteLength"].get<size_t>()));
        ++files;
        const std::string mime = image.value("mimeType", "");
        EXPECT_TRUE(sameTexels(bytes, path.string() + " image " + std::to_string(i) +
                                          (mime == "image/jpeg" ? " .jpg" : " .png")));
      }
    }
  }
  EXPECT_GT(files, 50u) << "fewer images than the collection holds";
}

// Hostile input to the in-process decoders: an error message, never a crash or an image.
TEST(NativeDecoders, TruncatedJpegIsAnError) {
  const Bytes jpeg = rt::test::encodeJpeg({.width = 32, .height = 32}, texture(32, 32, 3, 3));
  ASSERT_FALSE(jpeg.empty());
  for (size_t size = 3; size + 2 < jpeg.size(); ++size) {  // FF D8 FF to all but EOI
    std::string error;
    EXPECT_FALSE(
        rt::decodeImage(Bytes(jpeg.begin(), jpeg.begin() + long(size)), ".jpg", false, error))
        << "cut at " << size;
    EXPECT_FALSE(error.empty()) << "cut at " << size;
  }
  for (const bool progressive : {false, true}) {
    const Bytes big = rt::test::encodeJpeg(
        {.width = 256, .height = 256, .progressive = progressive}, texture(256, 256, 3, 4));
    std::string error;
    EXPECT_FALSE(
        rt::decodeImage(Bytes(big.begin(), big.begin() + long(big.size() / 2)), "", false, error));
    EXPECT_NE(error.find("Premature end of JPEG file"), std::string::npos) << error;
  }
  EXPECT_FALSE(rt::imageDecoderLoaded()) << "a JPEG went to the module";
}

TEST(NativeDecoders, HugeJpegHeaderIsRefusedBeforeAllocating) {
  Bytes jpeg = rt::test::encodeJpeg({.width = 16, .height = 16}, texture(16, 16, 3, 5));
  ASSERT_FALSE(jpeg.empty());
  // The frame header: FF C0, length, precision, then height and width (big-endian).
  size_t sof = 2;
  while (sof + 9 < jpeg.size() && !(jpeg[sof] == 0xFF && jpeg[sof + 1] == 0xC0)) ++sof;
  ASSERT_LT(sof + 9, jpeg.size());
  for (const auto& [w, h] :
       std::vector<std::pair<int, int>>{{16385, 16}, {16, 30000}, {30000, 30000}}) {
    Bytes huge = jpeg;
    huge[sof + 5] = uint8_t(h >> 8), huge[sof + 6] = uint8_t(h);
    huge[sof + 7] = uint8_t(w >> 8), huge[sof + 8] = uint8_t(w);
    std::string error;
    EXPECT_FALSE(rt::decodeImage(huge, ".jpg", false, error));
    EXPECT_NE(error.find(std::to_string(w) + " x " + std::to_string(h)), std::string::npos)
        << error;
    EXPECT_NE(error.find("16384 x 16384"), std::string::npos) << error;
  }
}

TEST(NativeDecoders, CorruptPngIsAnError) {
  const PngSpec spec{.width = 16, .height = 16, .colorType = PNG_COLOR_TYPE_RGB};
  const Bytes png = rt::test::encodePng(spec, texture(16, 16, 3, 6));
  ASSERT_FALSE(png.empty());
  std::string error;
  // A critical chunk's CRC wrong: IHDR's, then the image data's.
  Bytes badHeader = png;
  badHeader[29] ^= 0x01;
  EXPECT_FALSE(rt::decodeImage(badHeader, ".png", false, error));
  EXPECT_NE(error.find("CRC"), std::string::npos) << error;
  Bytes badData = png;
  badData[45] ^= 0x40;  // inside IDAT's compressed data
  EXPECT_FALSE(rt::decodeImage(badData, ".png", false, error));
  EXPECT_NE(error.find("png: "), std::string::npos) << error;
  // A header claiming the largest accepted size, in a few hundred bytes: refused before the
  // 4 GiB of texels are allocated.
  Bytes ihdr(png.begin() + 16, png.begin() + 29);
  ihdr[0] = ihdr[4] = 0, ihdr[1] = ihdr[5] = 0, ihdr[2] = ihdr[6] = 0x40, ihdr[3] = ihdr[7] = 0;
  Bytes claiming(png.begin(), png.begin() + 8);
  const Bytes header = rt::test::pngChunk("IHDR", ihdr);
  claiming.insert(claiming.end(), header.begin(), header.end());
  claiming.insert(claiming.end(), png.begin() + 33, png.end());
  EXPECT_FALSE(rt::decodeImage(claiming, ".png", false, error));
  EXPECT_NE(error.find("cannot hold the 16384 x 16384 image"), std::string::npos) << error;
  // A wrong signature is no PNG: the module's readers see it and none recognises it.
  Bytes badSignature = png;
  badSignature[1] = 'Q';
  EXPECT_FALSE(rt::decodeImage(badSignature, ".png", false, error));
  EXPECT_FALSE(error.empty());
  // Cut anywhere before the image data ends.
  for (size_t size = 8; size + 12 < png.size(); ++size) {
    EXPECT_FALSE(
        rt::decodeImage(Bytes(png.begin(), png.begin() + long(size)), ".png", false, error))
        << "cut at " << size;
    EXPECT_FALSE(error.empty()) << "cut at " << size;
  }
  // Corrupt a byte anywhere: an image or an error, never a crash (run under ASan too).
  std::mt19937 random(77);
  for (int trial = 0; trial < 2000; ++trial) {
    Bytes mutated = png;
    mutated[8 + random() % (mutated.size() - 8)] = uint8_t(random());
    if (!rt::decodeImage(mutated, ".png", false, error)) {
      EXPECT_FALSE(error.empty());
    }
  }
}

TEST(NativeDecoders, CorruptJpegIsAnErrorOrAnImage) {
  const Bytes jpeg =
      rt::test::encodeJpeg({.width = 24, .height = 24, .progressive = true}, texture(24, 24, 3, 8));
  std::mt19937 random(78);
  for (int trial = 0; trial < 2000; ++trial) {
    Bytes mutated = jpeg;
    for (int k = 0; k < 3; ++k) mutated[3 + random() % (mutated.size() - 3)] = uint8_t(random());
    std::string error;
    const auto image = rt::decodeImage(mutated, ".jpg", false, error);
    if (!image)
      EXPECT_FALSE(error.empty());
    else
      EXPECT_EQ(image->texels.size(), size_t(image->width) * size_t(image->height));
  }
}

// glTF's textures are PNG or JPEG: loading the shared textured models decodes every image in
// process, and OpenImageIO is never mapped.
TEST(NativeDecoders, TexturedModelsDoNotLoadTheModule) {
  const fs::path root = "../shared/scenes-ext/khronos";
  if (!fs::is_directory(root))
    GTEST_SKIP() << root << " is absent (the shared scene collection beside the project)";
  const auto openImageIOMapped = [] {
    std::ifstream maps("/proc/self/maps");
    for (std::string line; std::getline(maps, line);)
      if (line.find("libOpenImageIO") != std::string::npos) return true;
    return false;
  };
  // When the suite runs in one process (not under ctest), the comparisons have mapped it.
  if (openImageIOMapped()) GTEST_SKIP() << "OpenImageIO is mapped already; run this test alone";
  for (const char* model :
       {"Duck/glTF-Binary/Duck.glb", "CesiumMilkTruck/glTF-Binary/CesiumMilkTruck.glb"}) {
    std::vector<std::string> warnings;
    const rt::Scene scene = rt::loadGltf(root / model, warnings);
    EXPECT_EQ(scene.images.size(), 1u) << model;
    EXPECT_FALSE(rt::imageDecoderLoaded()) << model;
  }
  EXPECT_FALSE(openImageIOMapped());
}

// Decodes in several threads at once give what one thread gives (the decoders share only
// read-only tables).
TEST(NativeDecoders, ThreadsDecodeAtOnce) {
  const Bytes png = rt::test::encodePng(
      {.width = 64, .height = 48, .colorType = PNG_COLOR_TYPE_RGB_ALPHA, .interlaced = true},
      texture(64, 48, 4, 11));
  const Bytes jpeg = rt::test::encodeJpeg({.width = 64, .height = 48, .progressive = true},
                                          texture(64, 48, 3, 12));
  std::string error;
  const auto pngAlone = rt::decodeImage(png, "", true, error);
  const auto jpegAlone = rt::decodeImage(jpeg, "", true, error);
  ASSERT_TRUE(pngAlone && jpegAlone) << error;
  std::vector<int> mismatches(8, 0);
  std::vector<std::thread> threads;
  for (size_t t = 0; t < mismatches.size(); ++t)
    threads.emplace_back([&, t] {
      for (int round = 0; round < 50; ++round) {
        std::string e;
        const auto image = rt::decodeImage(t % 2 ? jpeg : png, "", true, e);
        const auto& alone = t % 2 ? jpegAlone : pngAlone;
        if (!image || image->texels != alone->texels) ++mismatches[t];
      }
    });
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(mismatches, std::vector<int>(8, 0));
}
