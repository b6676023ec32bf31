// Reading EXR images back, comparing framebuffers, and the regression pins in tests/reference:
// each scene renders within its stored tolerance of the image it gave before (a pin, written by rt
// itself), and each pin agrees with the double-precision naive reference (the independent check).
#include "image_compare.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <ImfTiledOutputFile.h>
#include <gtest/gtest.h>
#include <half.h>

#include "embree_intersector.h"
#include "image_output.h"
#include "input_error.h"
#include "naive_intersector.h"
#include "renderer.h"
#include "scene_loader.h"

namespace fs = std::filesystem;
using rt::Color;
using rt::Framebuffer;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

uint32_t bitsOf(float f) {
  uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void writeBytes(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

class TempDir : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("rt_compare_" + std::to_string(::getpid()) + "_" +
                                        info->test_suite_name() + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// A small image with distinct values in every channel, including the awkward ones.
Framebuffer testImage() {
  Framebuffer f(7, 5);
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x)
      f.at(x, y) =
          Color(0.1f * float(x) + 0.013f * float(y), float(y) - 2.5f, 1.0f / float(1 + x + 7 * y));
  f.at(0, 0) = Color(kInf, -kInf, -0.0f);
  f.at(1, 0) = Color(1e-40f, 65504.0f, 3.0e38f);  // a float denormal, half's largest, beyond half
  f.at(2, 0) = Color(kNaN, 1e-5f, -7.25f);
  return f;
}

// Expects readExr to throw an InputError whose message names the file (and contains `detail`).
void expectRejected(const fs::path& file, const std::string& detail = "") {
  try {
    rt::readExr(file);
    ADD_FAILURE() << "readExr accepted " << file;
  } catch (const rt::InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(file.string()), std::string::npos) << message;
    EXPECT_NE(message.find(detail), std::string::npos) << message;
  }
}

// Overwrites the value of a header attribute in an EXR's bytes (name\0type\0size value).
void patchAttribute(std::string& bytes, const std::string& name, const std::string& type,
                    const void* value, size_t size) {
  const std::string key = name + '\0' + type + '\0';
  const size_t at = bytes.find(key);
  ASSERT_NE(at, std::string::npos) << name;
  std::memcpy(&bytes[at + key.size() + 4], value, size);
}

}  // namespace

// ---- readExr ----

using ReadExr = TempDir;

TEST_F(ReadExr, FloatRoundTripIsBitExact) {
  const Framebuffer original = testImage();
  const fs::path file = dir_ / "float.exr";
  rt::writeImage(file, original);
  const Framebuffer back = rt::readExr(file);
  ASSERT_EQ(back.width, original.width);
  ASSERT_EQ(back.height, original.height);
  ASSERT_EQ(back.pixels.size(), original.pixels.size());
  for (size_t i = 0; i < original.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(bitsOf(back.pixels[i][c]), bitsOf(original.pixels[i][c]))
          << "pixel " << i << " channel " << c;
}

TEST_F(ReadExr, HalfRoundTripGivesTheHalfValues) {
  const Framebuffer original = testImage();
  const fs::path file = dir_ / "half.exr";
  rt::writeImage(file, original, rt::ImageWriteOptions{true});
  const Framebuffer back = rt::readExr(file);
  ASSERT_EQ(back.width, original.width);
  ASSERT_EQ(back.height, original.height);
  size_t rounded = 0;
  for (size_t i = 0; i < original.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const float want = float(::half(original.pixels[i][c]));
      EXPECT_EQ(bitsOf(back.pixels[i][c]), bitsOf(want)) << "pixel " << i << " channel " << c;
      if (bitsOf(want) != bitsOf(original.pixels[i][c])) ++rounded;
    }
  EXPECT_GT(rounded, 10u);  // the file really held halves, not the floats
}

// Other writers: an offset data window, PIZ compression, mixed channel types and an extra channel;
// and a tiled, mipmapped file.
TEST_F(ReadExr, ReadsOffsetDataWindowsMixedTypesAndTiles) {
  const int w = 5, h = 3, x0 = -2, y0 = 10;
  std::vector<::half> r(size_t(w * h));
  std::vector<float> g(size_t(w * h)), a(size_t(w * h), 1.0f);
  std::vector<uint32_t> b(size_t(w * h));
  for (int i = 0; i < w * h; ++i) {
    r[size_t(i)] = ::half(0.25f * float(i));
    g[size_t(i)] = -1.5f * float(i);
    b[size_t(i)] = uint32_t(100 + i);
  }
  const auto slice = [&](Imf::PixelType type, void* data, size_t size) {
    return Imf::Slice::Make(type, data, Imath::Box2i({x0, y0}, {x0 + w - 1, y0 + h - 1}), size,
                            size * size_t(w));
  };
  const auto channels = [](Imf::Header& header) {
    header.channels().insert("R", Imf::Channel(Imf::HALF));
    header.channels().insert("G", Imf::Channel(Imf::FLOAT));
    header.channels().insert("B", Imf::Channel(Imf::UINT));
    header.channels().insert("A", Imf::Channel(Imf::FLOAT));
  };
  const auto frameBuffer = [&] {
    Imf::FrameBuffer fb;
    fb.insert("R", slice(Imf::HALF, r.data(), sizeof(::half)));
    fb.insert("G", slice(Imf::FLOAT, g.data(), sizeof(float)));
    fb.insert("B", slice(Imf::UINT, b.data(), sizeof(uint32_t)));
    fb.insert("A", slice(Imf::FLOAT, a.data(), sizeof(float)));
    return fb;
  };
  const Imath::Box2i display({0, 0}, {63, 63}), data({x0, y0}, {x0 + w - 1, y0 + h - 1});
  const fs::path scanline = dir_ / "piz.exr", tiled = dir_ / "tiled.exr";
  {
    Imf::Header header(display, data);
    header.compression() = Imf::PIZ_COMPRESSION;
    channels(header);
    Imf::OutputFile out(scanline.c_str(), header);
    out.setFrameBuffer(frameBuffer());
    out.writePixels(h);
  }
  {
    Imf::Header header(display, data);
    header.compression() = Imf::RLE_COMPRESSION;
    header.setTileDescription(Imf::TileDescription(2, 2, Imf::MIPMAP_LEVELS));
    channels(header);
    Imf::TiledOutputFile out(tiled.c_str(), header);
    out.setFrameBuffer(frameBuffer());
    out.writeTiles(0, out.numXTiles(0) - 1, 0, out.numYTiles(0) - 1, 0);
    // The smaller levels hold other values, which must not leak into level 0.
    std::vector<::half> r2(r.size(), ::half(9.0f));
    std::vector<float> g2(g.size(), 9.0f), a2(a.size(), 9.0f);
    std::vector<uint32_t> b2(b.size(), 9);
    Imf::FrameBuffer small;
    small.insert("R", slice(Imf::HALF, r2.data(), sizeof(::half)));
    small.insert("G", slice(Imf::FLOAT, g2.data(), sizeof(float)));
    small.insert("B", slice(Imf::UINT, b2.data(), sizeof(uint32_t)));
    small.insert("A", slice(Imf::FLOAT, a2.data(), sizeof(float)));
    out.setFrameBuffer(small);
    for (int level = 1; level < out.numLevels(); ++level)
      out.writeTiles(0, out.numXTiles(level) - 1, 0, out.numYTiles(level) - 1, level);
  }
  for (const fs::path& file : {scanline, tiled}) {
    SCOPED_TRACE(file.filename().string());
    const Framebuffer f = rt::readExr(file);
    ASSERT_EQ(f.width, w);
    ASSERT_EQ(f.height, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const int i = y * w + x;  // row 0 of the framebuffer is the data window's top row
        EXPECT_EQ(f.at(x, y), Color(0.25f * float(i), -1.5f * float(i), float(100 + i)))
            << x << ", " << y;
      }
  }
}

TEST_F(ReadExr, RejectsMissingEmptyAndForeignFiles) {
  expectRejected(dir_ / "missing.exr", "no such file");
  expectRejected(dir_, "directory");
  writeBytes(dir_ / "empty.exr", "");
  expectRejected(dir_ / "empty.exr", "not an OpenEXR file");
  // A real PNG, renamed.
  Framebuffer image(4, 3);
  rt::writeImage(dir_ / "image.png", image);
  fs::rename(dir_ / "image.png", dir_ / "png.exr");
  ASSERT_EQ(slurp(dir_ / "png.exr").substr(1, 3), "PNG");
  expectRejected(dir_ / "png.exr", "not an OpenEXR file");
  writeBytes(dir_ / "short.exr", std::string("\x76\x2f\x31\x01", 4));
  expectRejected(dir_ / "short.exr", "not an OpenEXR file");
}

TEST_F(ReadExr, RejectsTruncatedFiles) {
  Framebuffer image(64, 48);
  for (size_t i = 0; i < image.pixels.size(); ++i)
    image.pixels[i] = Color(float(i % 97) / 97.0f, 0.5f, float(i));
  const fs::path whole = dir_ / "whole.exr";
  rt::writeImage(whole, image);
  ASSERT_NO_THROW(rt::readExr(whole));
  const std::string bytes = slurp(whole);
  ASSERT_GT(bytes.size(), 1000u);
  // The first half (pixels missing) and the first 40 bytes (inside the header).
  for (size_t keep : {bytes.size() / 2, size_t(40), bytes.size() - 1}) {
    const fs::path cut = dir_ / ("cut" + std::to_string(keep) + ".exr");
    writeBytes(cut, bytes.substr(0, keep));
    SCOPED_TRACE(keep);
    expectRejected(cut);
  }
}

TEST_F(ReadExr, RejectsFilesWithoutRgb) {
  const fs::path file = dir_ / "luminance.exr";
  {
    Imf::Header header(4, 4);
    header.channels().insert("Y", Imf::Channel(Imf::FLOAT));
    header.channels().insert("R", Imf::Channel(Imf::FLOAT));
    std::vector<float> y(16, 0.5f);
    Imf::FrameBuffer fb;
    fb.insert("Y", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(y.data()), sizeof(float),
                              4 * sizeof(float)));
    fb.insert("R", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(y.data()), sizeof(float),
                              4 * sizeof(float)));
    Imf::OutputFile out(file.c_str(), header);
    out.setFrameBuffer(fb);
    out.writePixels(4);
  }
  expectRejected(file, "no G channel");
}

// Headers that promise more than the file holds: checked before anything is allocated by them.
TEST_F(ReadExr, RejectsHostileHeaders) {
  const fs::path good = dir_ / "good.exr";
  rt::writeImage(good, Framebuffer(4, 4));
  const std::string bytes = slurp(good);

  // A data window 40000 wide.
  std::string wide = bytes;
  const int32_t window[4] = {0, 0, 39999, 3};
  patchAttribute(wide, "dataWindow", "box2i", window, sizeof window);
  writeBytes(dir_ / "wide.exr", wide);
  expectRejected(dir_ / "wide.exr", "40000x4");

  // A data window whose width overflows an int.
  const int32_t overflow[4] = {-2147483647, 0, 2147483647, 3};
  patchAttribute(wide, "dataWindow", "box2i", overflow, sizeof overflow);
  writeBytes(dir_ / "overflow.exr", wide);
  expectRejected(dir_ / "overflow.exr", "outside 1..32768");

  // An attribute claiming 2 GiB.
  std::string huge = bytes;
  const std::string key = std::string("compression") + '\0' + "compression" + '\0';
  const size_t at = huge.find(key);
  ASSERT_NE(at, std::string::npos);
  const int32_t size = 0x7fffffff;
  std::memcpy(&huge[at + key.size()], &size, 4);
  writeBytes(dir_ / "huge.exr", huge);
  expectRejected(dir_ / "huge.exr", "larger than the file");

  // A tiled file whose data window grows to 32768² in 1×1 tiles: 2^30 tile offsets.
  const fs::path tiled = dir_ / "tiled.exr";
  {
    Imf::Header header(4, 4);
    header.setTileDescription(Imf::TileDescription(1, 1, Imf::ONE_LEVEL));
    for (const char* c : {"R", "G", "B"}) header.channels().insert(c, Imf::Channel(Imf::FLOAT));
    std::vector<Color> pixels(16, Color(0.5f));
    Imf::FrameBuffer fb;
    char* base = reinterpret_cast<char*>(pixels.data());
    for (int c = 0; c < 3; ++c)
      fb.insert(std::string(1, "RGB"[c]),
                Imf::Slice(Imf::FLOAT, base + 4 * c, sizeof(Color), 4 * sizeof(Color)));
    Imf::TiledOutputFile out(tiled.c_str(), header);
    out.setFrameBuffer(fb);
    out.writeTiles(0, 3, 0, 3);
  }
  ASSERT_NO_THROW(rt::readExr(tiled));
  std::string big = slurp(tiled);
  const int32_t bigWindow[4] = {0, 0, 32767, 32767};
  patchAttribute(big, "dataWindow", "box2i", bigWindow, sizeof bigWindow);
  writeBytes(dir_ / "many-tiles.exr", big);
  expectRejected(dir_ / "many-tiles.exr", "too large or too many");
}

// ---- compareImages and describe ----

namespace {
Framebuffer gradient(int w, int h) {
  Framebuffer f(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) f.at(x, y) = Color(0.5f, float(x) / float(w), float(y) / float(h));
  return f;
}
}  // namespace

TEST(CompareImages, IdenticalImagesDoNotDiffer) {
  const Framebuffer a = gradient(20, 10);
  const rt::ImageComparison c = rt::compareImages(a, a, 0.0);
  EXPECT_EQ(c.rmse, 0.0);
  EXPECT_EQ(c.maxAbs, 0.0);
  EXPECT_EQ(c.pixelsOver, 0u);
  EXPECT_EQ(c.fractionOver, 0.0);
  EXPECT_EQ(c.worstX, -1);
  EXPECT_EQ(c.worstY, -1);
}

TEST(CompareImages, OnePerturbedPixel) {
  const int w = 20, h = 10, n = w * h;
  const Framebuffer a = gradient(w, h);
  Framebuffer b = a;
  b.at(13, 7).x = 0.51f;  // from 0.5
  const double d = double(0.51f) - 0.5;
  ASSERT_NEAR(d, 0.01, 1e-7);
  const rt::ImageComparison c = rt::compareImages(b, a, 1e-3);
  EXPECT_EQ(c.pixelsOver, 1u);
  EXPECT_DOUBLE_EQ(c.fractionOver, 1.0 / n);
  EXPECT_EQ(c.maxAbs, d);
  EXPECT_EQ(c.worstX, 13);
  EXPECT_EQ(c.worstY, 7);
  // One squared difference over the 3·N channel values.
  EXPECT_DOUBLE_EQ(c.rmse, std::sqrt(d * d / (3.0 * n)));
  EXPECT_NEAR(c.rmse, 0.01 / std::sqrt(600.0), 1e-8);
  // Symmetric, and not over a tolerance it does not exceed.
  EXPECT_EQ(rt::compareImages(a, b, 1e-3).pixelsOver, 1u);
  EXPECT_EQ(rt::compareImages(a, b, 0.02).pixelsOver, 0u);
  EXPECT_EQ(rt::compareImages(a, b, d).pixelsOver, 0u);  // "exceeds": equal is within
  EXPECT_EQ(rt::compareImages(a, b, 0.02).maxAbs, d);
}

TEST(CompareImages, CountsPixelsNotChannels) {
  const Framebuffer a = gradient(8, 8);
  Framebuffer b = a;
  b.at(1, 1) += Color(0.1f, 0.1f, 0.1f);  // three channels over: one pixel
  b.at(2, 5).z += 0.2f;                   // the worst
  b.at(3, 3).y += 0.0001f;                // under the tolerance
  const rt::ImageComparison c = rt::compareImages(b, a, 1e-2);
  EXPECT_EQ(c.pixelsOver, 2u);
  EXPECT_DOUBLE_EQ(c.fractionOver, 2.0 / 64.0);
  EXPECT_EQ(c.worstX, 2);
  EXPECT_EQ(c.worstY, 5);
  EXPECT_NEAR(c.maxAbs, 0.2, 1e-6);
}

TEST(CompareImages, NaNIsAnInfiniteDifference) {
  const Framebuffer a = gradient(6, 4);
  for (bool inReference : {false, true}) {
    Framebuffer b = a;
    b.at(4, 2).y = kNaN;
    const rt::ImageComparison c =
        inReference ? rt::compareImages(a, b, 1e-3) : rt::compareImages(b, a, 1e-3);
    EXPECT_EQ(c.pixelsOver, 1u);
    EXPECT_EQ(c.maxAbs, std::numeric_limits<double>::infinity());
    EXPECT_EQ(c.worstX, 4);
    EXPECT_EQ(c.worstY, 2);
    EXPECT_TRUE(std::isinf(c.rmse));
  }
  // NaN against NaN is no match either; equal infinities are.
  Framebuffer n = a;
  n.at(0, 0).x = kNaN;
  n.at(1, 0).x = kInf;
  const rt::ImageComparison c = rt::compareImages(n, n, 1e-3);
  EXPECT_EQ(c.pixelsOver, 1u);
  EXPECT_EQ(c.worstX, 0);
  Framebuffer inf = a;
  inf.at(1, 0).x = kInf;
  EXPECT_EQ(rt::compareImages(inf, inf, 0.0).maxAbs, 0.0);
  EXPECT_EQ(rt::compareImages(inf, a, 0.0).maxAbs, std::numeric_limits<double>::infinity());
}

TEST(CompareImages, RejectsSizeMismatchAndBadTolerance) {
  const Framebuffer a = gradient(6, 4);
  EXPECT_THROW(rt::compareImages(a, gradient(4, 6), 1e-3), std::invalid_argument);
  EXPECT_THROW(rt::compareImages(a, gradient(6, 5), 1e-3), std::invalid_argument);
  Framebuffer broken = a;
  broken.pixels.pop_back();
  EXPECT_THROW(rt::compareImages(broken, a, 1e-3), std::invalid_argument);
  EXPECT_THROW(rt::compareImages(a, a, -1e-3), std::invalid_argument);
  EXPECT_THROW(rt::compareImages(a, a, std::nan("")), std::invalid_argument);
  EXPECT_NO_THROW(rt::compareImages(a, a, 0.0));
}

TEST(Describe, OneLineWithTheFigures) {
  rt::ImageComparison c;
  c.rmse = 1.2e-5;
  c.maxAbs = 3.4e-4;
  c.worstX = 12;
  c.worstY = 40;
  EXPECT_EQ(
      rt::describe(c, "REF", 1e-3),
      "compare REF: RMSE 1.2e-05, max |Δ| 3.4e-04 at (12, 40), 0.00% of pixels (0) over 1e-03");
  c.pixelsOver = 3;
  c.fractionOver = 3.0 / 19200.0;
  EXPECT_EQ(rt::describe(c, "a/b.exr", 2.5e-4),
            "compare a/b.exr: RMSE 1.2e-05, max |Δ| 3.4e-04 at (12, 40), 0.02% of pixels (3) over "
            "2.5e-04");
  EXPECT_EQ(rt::describe(rt::ImageComparison{}, "REF", 0.0),
            "compare REF: RMSE 0.0e+00, max |Δ| 0.0e+00, 0.00% of pixels (0) over 0e+00");
}

// ---- regression pins: images rt wrote, kept to catch any change ----

namespace {

const fs::path kSource = RT_SOURCE_DIR;
const fs::path kReferences = kSource / "tests" / "reference";

std::vector<fs::path> referenceImages() {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(kReferences))
    if (entry.path().extension() == ".exr") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

// The first line that is neither blank nor a # comment, as one number.
double readTolerance(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    size_t used = 0;
    const double t = std::stod(line, &used);
    if (line.find_first_not_of(" \t\r", used) != std::string::npos)
      throw std::runtime_error("junk in " + file.string());
    return t;
  }
  throw std::runtime_error("no tolerance in " + file.string());
}

// whitted-160x120.exr → scenes/whitted.json.
fs::path sceneFor(const fs::path& reference) {
  const std::string stem = reference.stem().string();
  return kSource / "scenes" / (stem.substr(0, stem.find('-')) + ".json");
}

}  // namespace

TEST(RegressionPin, EveryPinHasASceneAndATolerance) {
  const std::vector<fs::path> refs = referenceImages();
  ASSERT_GE(refs.size(), 2u);
  for (const fs::path& ref : refs) {
    SCOPED_TRACE(ref.filename().string());
    EXPECT_TRUE(fs::is_regular_file(sceneFor(ref))) << sceneFor(ref);
    fs::path tolerance = ref;
    tolerance.replace_extension(".tolerance");
    ASSERT_TRUE(fs::is_regular_file(tolerance));
    const double t = readTolerance(tolerance);
    EXPECT_GE(t, 0.0);
    EXPECT_LE(t, 1e-2);  // a looser tolerance would not catch a visible change
    const std::string comment = slurp(tolerance);
    EXPECT_NE(comment.find('#'), std::string::npos) << "the tolerance needs its reason";
  }
}

TEST(RegressionPin, ScenesRenderAsTheirPins) {
  const std::vector<fs::path> refs = referenceImages();
  ASSERT_GE(refs.size(), 2u);
  for (const fs::path& ref : refs) {
    SCOPED_TRACE(ref.filename().string());
    const Framebuffer reference = rt::readExr(ref);
    fs::path toleranceFile = ref;
    toleranceFile.replace_extension(".tolerance");
    const double tolerance = readTolerance(toleranceFile);
    // A reference worth the name is not flat.
    const auto [lo, hi] = std::minmax_element(
        reference.pixels.begin(), reference.pixels.end(),
        [](const Color& a, const Color& b) { return a.x + a.y + a.z < b.x + b.y + b.z; });
    ASSERT_GT(hi->x + hi->y + hi->z, lo->x + lo->y + lo->z + 0.5f);

    std::vector<std::string> warnings;
    rt::Scene scene = rt::loadScene(sceneFor(ref), warnings);
    scene.image.width = reference.width;
    scene.image.height = reference.height;
    const rt::EmbreeIntersector intersector(scene);
    const Framebuffer image = rt::render(scene, intersector).image;
    const rt::ImageComparison c = rt::compareImages(image, reference, tolerance);
    EXPECT_EQ(c.pixelsOver, 0u) << rt::describe(c, ref.string(), tolerance);
    std::printf("%s\n", rt::describe(c, ref.filename().string(), tolerance).c_str());
  }
}

// The pins' independent check: rendered by the naive backend in double with the watertight test,
// the accuracy reference, each pin matches to a few float roundings wherever a pixel's rays take
// the same path; a path that flips (a silhouette, a shadow or refraction edge met within rounding)
// may differ by anything, and such pixels are few.
TEST(RegressionPin, PinsAgreeWithTheDoubleNaiveReference) {
  const std::vector<fs::path> refs = referenceImages();
  ASSERT_GE(refs.size(), 2u);
  rt::NaiveOptions naiveDouble;
  naiveDouble.precision = rt::Precision::Double;
  naiveDouble.triangleTest = rt::TriangleTest::Watertight;
  for (const fs::path& ref : refs) {
    SCOPED_TRACE(ref.filename().string());
    const Framebuffer pin = rt::readExr(ref);
    std::vector<std::string> warnings;
    rt::Scene scene = rt::loadScene(sceneFor(ref), warnings);
    scene.image.width = pin.width;
    scene.image.height = pin.height;
    const rt::NaiveIntersector naive(scene, naiveDouble);
    const Framebuffer reference = rt::render(scene, naive).image;
    // 1e-4 is far above float rounding in shading (1e-6) and below one 8-bit sRGB step (>= 3e-4);
    // the pixels whose path flips get 0.1% of the image, the bound the mesh-scene backend tests
    // use.
    const rt::ImageComparison c = rt::compareImages(pin, reference, 1e-4);
    std::printf("%s\n",
                rt::describe(c, ref.filename().string() + " against naive double", 1e-4).c_str());
    EXPECT_LE(c.pixelsOver, pin.pixels.size() / 1000) << rt::describe(c, ref.string(), 1e-4);
    EXPECT_LT(c.rmse, 1e-3) << rt::describe(c, ref.string(), 1e-4);
  }
}

// ---- the CLI: rt render --compare REF [--tolerance E] ----

namespace {

class CompareCli : public TempDir {
 protected:
  struct Result {
    int status = -1;
    std::string output;  // stdout and stderr
  };

  Result run(const std::string& args) {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string command =
        std::string(RT_BINARY) + " " + args + " >" + out.string() + " 2>" + err.string();
    const int raw = std::system(command.c_str());
    return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(out) + slurp(err)};
  }

  std::string renderArgs() const {
    return "render " + (kSource / "scenes" / "whitted.json").string() +
           " --width 160 --height 120 -q -o " + (dir_ / "x.exr").string();
  }
  const fs::path reference_ = kReferences / "whitted-160x120.exr";
};

}  // namespace

TEST_F(CompareCli, MatchingRenderExitsZero) {
  const Result r = run(renderArgs() + " --compare " + reference_.string() + " --tolerance 1e-4");
  EXPECT_EQ(r.status, 0) << r.output;
  // The describe() line; the reference may be named as given or by its file name.
  EXPECT_NE(r.output.find("compare "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("whitted-160x120.exr: RMSE "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("0.00% of pixels (0) over 1e-04"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir_ / "x.exr"));
}

TEST_F(CompareCli, OnePixelOffExitsThreeAndSaysWhere) {
  Framebuffer perturbed = rt::readExr(reference_);
  perturbed.at(37, 51).y += 0.5f;
  const fs::path copy = dir_ / "perturbed.exr";
  rt::writeImage(copy, perturbed);
  const Result r = run(renderArgs() + " --compare " + copy.string() + " --tolerance 1e-4");
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("compare "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("perturbed.exr: RMSE "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("max |Δ| 5.0e-01 at (37, 51), 0.01% of pixels (1) over 1e-04"),
            std::string::npos)
      << r.output;
}
