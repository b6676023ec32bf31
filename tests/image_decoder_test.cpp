// Decoding texture images: exact values of small PNGs made here with libpng, refusal of oversized
// headers before allocating, garbage input, and that OpenImageIO is loaded only by the first
// image that is neither PNG nor JPEG (those two are decoded in process) and never linked into rt.
// image_decoder_paths_test.cpp compares the in-process decoders with the module texel for texel.
#include "image_decoder.h"

#include <png.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace fs = std::filesystem;
using rt::decodeImage;

namespace {

using Bytes = std::vector<unsigned char>;

void appendToBytes(png_structp png, png_bytep data, png_size_t size) {
  auto* out = static_cast<Bytes*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + size);
}

// A PNG encoded in memory: width × height pixels of `channels` samples (1 gray, 2 gray and alpha,
// 3 RGB, 4 RGBA) of 8 or 16 bits; samples row-major from the top row.
Bytes encodePng(int width, int height, int channels, int bitDepth,
                const std::vector<uint16_t>& samples) {
  const int bytesPerSample = bitDepth / 8;
  const size_t rowBytes = size_t(width) * channels * bytesPerSample;
  // Everything with a destructor is made before setjmp, so a longjmp skips none.
  Bytes pixels(rowBytes * height);
  for (size_t i = 0; i < samples.size() && i * bytesPerSample < pixels.size(); ++i) {
    if (bitDepth == 16) {
      pixels[2 * i] = uint8_t(samples[i] >> 8);  // PNG stores 16-bit samples big-endian
      pixels[2 * i + 1] = uint8_t(samples[i] & 0xff);
    } else {
      pixels[i] = uint8_t(samples[i]);
    }
  }
  std::vector<png_bytep> rows(height);
  for (int y = 0; y < height; ++y) rows[y] = pixels.data() + y * rowBytes;
  Bytes out;
  static const int kColorTypes[] = {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA,
                                    PNG_COLOR_TYPE_RGB, PNG_COLOR_TYPE_RGB_ALPHA};

  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    out.clear();
    return out;
  }
  png_set_write_fn(png, &out, appendToBytes, nullptr);
  png_set_IHDR(png, info, width, height, bitDepth, kColorTypes[channels - 1], PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_rows(png, info, rows.data());
  png_write_png(png, info, PNG_TRANSFORM_IDENTITY, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

uint32_t crc32(const unsigned char* data, size_t size) {
  uint32_t crc = 0xffffffffu;
  for (size_t i = 0; i < size; ++i) {
    crc ^= data[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

void appendBigEndian(Bytes& out, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(uint8_t(v >> shift));
}

void appendChunk(Bytes& out, const char* type, const Bytes& data) {
  appendBigEndian(out, uint32_t(data.size()));
  Bytes typed(type, type + 4);
  typed.insert(typed.end(), data.begin(), data.end());
  out.insert(out.end(), typed.begin(), typed.end());
  appendBigEndian(out, crc32(typed.data(), typed.size()));
}

// A well-formed PNG header (signature, IHDR with a correct CRC) claiming an 8-bit RGB image of
// width × height, followed by an empty IDAT and IEND: no pixel data at all.
Bytes pngClaiming(uint32_t width, uint32_t height) {
  Bytes out = {137, 'P', 'N', 'G', '\r', '\n', 26, '\n'};
  Bytes ihdr;
  appendBigEndian(ihdr, width);
  appendBigEndian(ihdr, height);
  ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});  // 8 bits, RGB, deflate, adaptive filter, progressive
  appendChunk(out, "IHDR", ihdr);
  appendChunk(out, "IDAT", {});
  appendChunk(out, "IEND", {});
  return out;
}

// A 1 × 1 24-bit BMP (blue, green, red): a format only the module reads.
Bytes bmp1x1(uint8_t r, uint8_t g, uint8_t b) {
  Bytes out = {'B', 'M'};
  const auto append32 = [&](uint32_t v) {
    for (int shift = 0; shift < 32; shift += 8) out.push_back(uint8_t(v >> shift));
  };
  append32(58);                             // file size: 14 + 40 header bytes, one padded row
  append32(0);                              // reserved
  append32(54);                             // pixel data offset
  append32(40);                             // BITMAPINFOHEADER
  append32(1);                              // width
  append32(1);                              // height (positive: bottom-up)
  out.insert(out.end(), {1, 0, 24, 0});     // one plane, 24 bits per pixel
  for (int i = 0; i < 6; ++i) append32(0);  // no compression, sizes and palette defaults
  out.insert(out.end(), {b, g, r, 0});      // the row, padded to 4 bytes
  return out;
}

bool openImageIOMapped() {
  std::ifstream maps("/proc/self/maps");
  for (std::string line; std::getline(maps, line);)
    if (line.find("libOpenImageIO") != std::string::npos) return true;
  return false;
}

std::string run(const std::string& command, int& status) {
  std::string output;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) {
    status = -1;
    return output;
  }
  char buffer[4096];
  for (size_t n; (n = fread(buffer, 1, sizeof buffer, pipe)) > 0;) output.append(buffer, n);
  status = pclose(pipe);
  return output;
}

// OpenImageIO turns an integer sample c of maximum m into c · (1/m) in float, within one ulp of
// the correctly rounded c / m (equal to it for 130 of the 256 8-bit values, among them 0, 128
// and 255).
::testing::AssertionResult isUnorm(float actual, int c, int max) {
  const float exact = float(c) / float(max);
  if (actual >= std::nextafter(exact, 0.0f) && actual <= std::nextafter(exact, 2.0f))
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << actual << " is not within one ulp of " << c << " / " << max << " = " << exact;
}

::testing::AssertionResult isUnorm8(glm::vec4 actual, int r, int g, int b, int a) {
  const int c[4] = {r, g, b, a};
  for (int i = 0; i < 4; ++i)
    if (auto result = isUnorm(actual[i], c[i], 255); !result)
      return result << " (channel " << i << ")";
  return ::testing::AssertionSuccess();
}

// The closed form of the sRGB decoding of an 8-bit value above the linear segment.
double srgbDecoded8(int c) { return std::pow((c / 255.0 + 0.055) / 1.055, 2.4); }

}  // namespace

// First in the file: when the tests run in one process (not under ctest), a later test would see
// the module already loaded.
TEST(ImageDecoder, OpenImageIOIsLoadedOnlyForOtherFormats) {
  if (rt::imageDecoderLoaded())
    GTEST_SKIP() << "an earlier test in this process loaded the module; run this test alone";
  EXPECT_FALSE(openImageIOMapped());
  std::string error;
  EXPECT_FALSE(decodeImage({}, ".png", false, error));  // no data: nothing to load for
  EXPECT_FALSE(rt::imageDecoderLoaded());
  EXPECT_FALSE(openImageIOMapped());

  // PNG and JPEG are decoded in process, whatever the hint says.
  const Bytes png = encodePng(1, 1, 3, 8, {1, 2, 3});
  ASSERT_TRUE(decodeImage(png, ".png", false, error)) << error;
  ASSERT_TRUE(decodeImage(png, ".webp", false, error)) << error;
  const Bytes jpeg = {0xFF, 0xD8, 0xFF, 0xD9};  // a signature, then the end of the image
  EXPECT_FALSE(decodeImage(jpeg, ".jpg", false, error));
  EXPECT_NE(error.find("jpeg: "), std::string::npos) << error;
  EXPECT_FALSE(rt::imageDecoderLoaded());
  EXPECT_FALSE(openImageIOMapped());

  const auto bmp = decodeImage(bmp1x1(10, 20, 30), ".bmp", false, error);
  ASSERT_TRUE(bmp) << error;
  EXPECT_TRUE(isUnorm8(bmp->texels[0], 10, 20, 30, 255));
  EXPECT_TRUE(rt::imageDecoderLoaded());
  EXPECT_TRUE(openImageIOMapped());
}

TEST(ImageDecoder, RtDoesNotLinkOpenImageIO) {
  int status = 0;
  run("command -v readelf", status);
  if (status != 0) GTEST_SKIP() << "readelf not found; cannot read rt's dynamic section";
  const std::string dynamic = run(std::string("readelf -d '") + RT_BINARY + "' 2>&1", status);
  ASSERT_EQ(status, 0) << dynamic;
  ASSERT_NE(dynamic.find("(NEEDED)"), std::string::npos) << dynamic;  // it is the section we mean
  EXPECT_EQ(dynamic.find("OpenImageIO"), std::string::npos) << dynamic;
  // The module is where the loader looks for it from BUILD/rt: lib/rt/ beside it.
  EXPECT_EQ(fs::path(RT_OIIO_MODULE).parent_path(),
            fs::path(RT_BINARY).parent_path() / "lib" / "rt");
  EXPECT_TRUE(fs::exists(RT_OIIO_MODULE));
}

TEST(ImageDecoder, ModuleExportsItsInterfaceAlone) {
  int status = 0;
  run("command -v nm", status);
  if (status != 0) GTEST_SKIP() << "nm not found";
  const std::string symbols =
      run(std::string("nm -D --defined-only '") + RT_OIIO_MODULE + "' 2>&1", status);
  ASSERT_EQ(status, 0) << symbols;
  std::vector<std::string> functions, data;
  std::istringstream lines(symbols);
  for (std::string address, type, name; lines >> address >> type >> name;) {
    if (type == "T" || type == "W" || type == "i") functions.push_back(name);
    if (type == "R" || type == "D") data.push_back(name);
  }
  std::sort(functions.begin(), functions.end());
  EXPECT_EQ(functions, (std::vector<std::string>{"rt_oiio_decode_image_v1", "rt_oiio_prepare_v1"}))
      << symbols;
  EXPECT_EQ(data, std::vector<std::string>{"rt_oiio_build_id"}) << symbols;
}

TEST(ImageDecoder, EightBitSrgbDecodesToTheClosedForm) {
  const Bytes png = encodePng(1, 1, 3, 8, {128, 0, 255});
  std::string error;
  const auto image = decodeImage(png, ".png", true, error);
  ASSERT_TRUE(image) << error;
  ASSERT_EQ(image->width, 1);
  ASSERT_EQ(image->height, 1);
  const glm::vec4 t = image->texels[0];
  EXPECT_NEAR(t.r, 0.2158, 1e-4);
  EXPECT_NEAR(t.r, srgbDecoded8(128), 1e-6);
  EXPECT_EQ(t.g, 0.0f);
  EXPECT_EQ(t.b, 1.0f);
  EXPECT_EQ(t.a, 1.0f);
}

TEST(ImageDecoder, EightBitValuesAreCOver255WithinAnUlpWithoutSrgb) {
  std::vector<uint16_t> ramp(256);
  for (int c = 0; c < 256; ++c) ramp[c] = uint16_t(c);
  const Bytes png = encodePng(256, 1, 1, 8, ramp);
  std::string error;
  const auto image = decodeImage(png, ".png", false, error);
  ASSERT_TRUE(image) << error;
  ASSERT_EQ(image->width, 256);
  for (int c = 0; c < 256; ++c) {
    EXPECT_TRUE(isUnorm(image->texels[c].r, c, 255));
    EXPECT_EQ(image->texels[c].g, image->texels[c].r);
    EXPECT_EQ(image->texels[c].b, image->texels[c].r);
    EXPECT_EQ(image->texels[c].a, 1.0f);
  }
  EXPECT_EQ(image->texels[0].r, 0.0f);
  EXPECT_EQ(image->texels[128].r, 128.0f / 255.0f);
  EXPECT_EQ(image->texels[255].r, 1.0f);
}

TEST(ImageDecoder, AlphaIsLinearAndStraight) {
  // Second texel: alpha 0 with a colour, which associating (premultiplying) alpha would erase.
  const Bytes png = encodePng(2, 1, 4, 8, {128, 128, 128, 128, 200, 100, 50, 0});
  std::string error;
  const auto srgb = decodeImage(png, ".png", true, error);
  ASSERT_TRUE(srgb) << error;
  EXPECT_NEAR(srgb->texels[0].r, srgbDecoded8(128), 1e-6);
  EXPECT_EQ(srgb->texels[0].a, 128.0f / 255.0f);
  EXPECT_NEAR(srgb->texels[1].r, srgbDecoded8(200), 1e-6);
  EXPECT_EQ(srgb->texels[1].a, 0.0f);

  const auto linear = decodeImage(png, ".png", false, error);
  ASSERT_TRUE(linear) << error;
  EXPECT_EQ(linear->texels[0], glm::vec4(128.0f / 255.0f));
  EXPECT_TRUE(isUnorm8(linear->texels[1], 200, 100, 50, 0));
}

TEST(ImageDecoder, GrayExpandsToRgb) {
  std::string error;
  const auto gray = decodeImage(encodePng(1, 1, 1, 8, {128}), ".png", true, error);
  ASSERT_TRUE(gray) << error;
  const float g = float(srgbDecoded8(128));
  EXPECT_NEAR(gray->texels[0].r, g, 1e-6);
  EXPECT_EQ(gray->texels[0].g, gray->texels[0].r);
  EXPECT_EQ(gray->texels[0].b, gray->texels[0].r);
  EXPECT_EQ(gray->texels[0].a, 1.0f);

  const auto grayAlpha = decodeImage(encodePng(1, 1, 2, 8, {128, 64}), ".png", true, error);
  ASSERT_TRUE(grayAlpha) << error;
  EXPECT_NEAR(grayAlpha->texels[0].r, g, 1e-6);
  EXPECT_EQ(grayAlpha->texels[0].g, grayAlpha->texels[0].r);
  EXPECT_EQ(grayAlpha->texels[0].b, grayAlpha->texels[0].r);
  EXPECT_EQ(grayAlpha->texels[0].a, 64.0f / 255.0f);
}

TEST(ImageDecoder, SixteenBitValuesAreCOver65535WithinAnUlp) {
  const std::vector<uint16_t> samples = {0, 32768, 65535, 1, 12345, 65534, 257, 40000, 65533};
  std::string error;
  const auto image = decodeImage(encodePng(3, 1, 3, 16, samples), ".png", false, error);
  ASSERT_TRUE(image) << error;
  ASSERT_EQ(image->width, 3);
  for (size_t i = 0; i < samples.size(); ++i)
    EXPECT_TRUE(isUnorm(image->texels[i / 3][int(i % 3)], samples[i], 65535)) << "sample " << i;
  EXPECT_EQ(image->texels[0], glm::vec4(0.0f, 32768.0f / 65535.0f, 1.0f, 1.0f));

  const auto rgba = decodeImage(encodePng(1, 1, 4, 16, {65535, 0, 0, 32768}), ".png", true, error);
  ASSERT_TRUE(rgba) << error;
  EXPECT_EQ(rgba->texels[0], glm::vec4(1.0f, 0.0f, 0.0f, 32768.0f / 65535.0f));
}

TEST(ImageDecoder, RowZeroIsTheTopRow) {
  // 2 × 3 gray, every texel distinct: top row 10, 20; then 30, 40; bottom row 50, 60.
  std::string error;
  const auto image =
      decodeImage(encodePng(2, 3, 1, 8, {10, 20, 30, 40, 50, 60}), ".png", false, error);
  ASSERT_TRUE(image) << error;
  ASSERT_EQ(image->width, 2);
  ASSERT_EQ(image->height, 3);
  ASSERT_EQ(image->texels.size(), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_TRUE(isUnorm(image->texels[i].r, 10 * (i + 1), 255)) << i;
}

TEST(ImageDecoder, FormatHintsOnlyChooseTheFirstReader) {
  const Bytes png = encodePng(1, 1, 3, 8, {10, 20, 30});
  for (const std::string hint :
       {".png", "png", "textures/albedo.PNG", "", ".jpg", "image.ktx2", "../../etc/passwd", "."}) {
    std::string error;
    const auto image = decodeImage(png, hint, false, error);
    ASSERT_TRUE(image) << "hint '" << hint << "': " << error;
    EXPECT_TRUE(isUnorm8(image->texels[0], 10, 20, 30, 255)) << "hint '" << hint << "'";
  }
}

TEST(ImageDecoder, FormatHintFromGltf) {
  using rt::imageFormatHint;
  EXPECT_EQ(imageFormatHint("image/png", "whatever.jpg"), ".png");
  EXPECT_EQ(imageFormatHint("image/jpeg", ""), ".jpg");
  EXPECT_EQ(imageFormatHint("IMAGE/JPEG", ""), ".jpg");
  EXPECT_EQ(imageFormatHint("image/webp", ""), ".webp");
  EXPECT_EQ(imageFormatHint("", "textures/Albedo.PNG"), ".png");
  EXPECT_EQ(imageFormatHint("", "a.b/texture.jpeg?v=2#x"), ".jpeg");
  EXPECT_EQ(imageFormatHint("", "a.b/texture"), "");
  EXPECT_EQ(imageFormatHint("", "data:image/png;base64,iVBORw0KGgo="), ".png");
  EXPECT_EQ(imageFormatHint("", "data:image/jpeg,xyz"), ".jpg");
  EXPECT_EQ(imageFormatHint("application/octet-stream", "t.png"), ".png");
  EXPECT_EQ(imageFormatHint("", ""), "");
}

TEST(ImageDecoder, LargestAcceptedDimensionIs16384) {
  std::string error;
  const auto widest = decodeImage(encodePng(16384, 1, 1, 8, {}), ".png", false, error);
  ASSERT_TRUE(widest) << error;
  EXPECT_EQ(widest->width, 16384);
  EXPECT_EQ(widest->texels.size(), 16384u);

  EXPECT_FALSE(decodeImage(encodePng(16385, 1, 1, 8, {}), ".png", false, error));
  EXPECT_NE(error.find("16385 x 1"), std::string::npos) << error;
  EXPECT_NE(error.find("16384 x 16384"), std::string::npos) << error;
  EXPECT_FALSE(decodeImage(encodePng(1, 16385, 1, 8, {}), ".png", false, error));
  EXPECT_NE(error.find("16384 x 16384"), std::string::npos) << error;
}

// A 30000 × 30000 header in a few dozen bytes would need 14.4 GB of float RGBA. The decode runs
// in a child whose address space is limited to 2 GiB, so allocating from the header fails the
// test (as an out-of-memory message instead of the limit's) rather than passing unseen.
TEST(ImageDecoder, HugeHeaderIsRefusedBeforeAllocating) {
  const Bytes small = encodePng(2, 2, 3, 8, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12});
  const Bytes huge = pngClaiming(30000, 30000);
  int pipeFds[2];
  ASSERT_EQ(pipe(pipeFds), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(pipeFds[0]);
    const rlim_t limit = rlim_t(2) << 30;
    const rlimit addressSpace{limit, limit};
    std::string report;
    std::string error;
#if defined(__SANITIZE_ADDRESS__)
    // AddressSanitizer's shadow memory needs far more address space than the limit: under
    // `make test-asan` its own cap (max_allocation_size_mb=2048, allocator_may_return_null=1)
    // makes an oversized allocation fail instead.
    const bool limited = true;
    (void)addressSpace;
#else
    const bool limited = setrlimit(RLIMIT_AS, &addressSpace) == 0;
#endif
    if (!limited)
      report = "setrlimit failed";
    else if (!decodeImage(small, ".png", false, error))  // the limit leaves room for real work
      report = "a 2 x 2 image failed under the limit: " + error;
    else if (decodeImage(huge, ".png", false, error))
      report = "the 30000 x 30000 header was decoded";
    else
      report = "refused: " + error;
    ssize_t written = write(pipeFds[1], report.data(), report.size());
    _exit(written == ssize_t(report.size()) ? 0 : 1);
  }
  close(pipeFds[1]);
  std::string report;
  char buffer[1024];
  for (ssize_t n; (n = read(pipeFds[0], buffer, sizeof buffer)) > 0;)
    report.append(buffer, size_t(n));
  close(pipeFds[0]);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
      << "child status " << status << ": " << report;
  EXPECT_EQ(report.rfind("refused: ", 0), 0u) << report;
  EXPECT_NE(report.find("30000 x 30000"), std::string::npos) << report;
  EXPECT_NE(report.find("16384 x 16384"), std::string::npos) << report;
}

TEST(ImageDecoder, GarbageIsAnErrorNeverACrash) {
  std::mt19937 random(12345);
  for (const size_t size : {1u, 7u, 8u, 64u, 4096u}) {
    Bytes garbage(size);
    for (unsigned char& b : garbage) b = uint8_t(random());
    for (const char* hint : {".png", ".jpg", ""}) {
      std::string error;
      EXPECT_FALSE(decodeImage(garbage, hint, false, error)) << size << " bytes, hint " << hint;
      EXPECT_FALSE(error.empty());
    }
  }
  // A hint naming no format falls back to sniffing, and says so.
  {
    std::string error;
    EXPECT_FALSE(decodeImage(Bytes(100, 0), "texture.ktx2", false, error));
    EXPECT_NE(error.find("'ktx2' names no format"), std::string::npos) << error;
  }
  // A PNG signature and nothing else.
  std::string error;
  EXPECT_FALSE(decodeImage(Bytes{137, 'P', 'N', 'G', '\r', '\n', 26, '\n'}, ".png", false, error));
  EXPECT_FALSE(error.empty());
}

TEST(ImageDecoder, TruncatedPngIsAnErrorNeverACrash) {
  std::vector<uint16_t> samples(8 * 8 * 3);
  for (size_t i = 0; i < samples.size(); ++i) samples[i] = uint16_t((i * 37) & 0xff);
  const Bytes png = encodePng(8, 8, 3, 8, samples);
  const size_t iendSize = 12;  // the last chunk carries no data; a file cut inside it is complete
  ASSERT_GT(png.size(), iendSize);
  for (size_t size = 0; size < png.size() - iendSize; ++size) {
    const Bytes truncated(png.begin(), png.begin() + long(size));
    std::string error;
    EXPECT_FALSE(decodeImage(truncated, ".png", false, error)) << "cut at " << size;
    EXPECT_FALSE(error.empty()) << "cut at " << size;
  }
}
