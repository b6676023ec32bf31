// Writing PNG and EXR files: sRGB encoding, the bytes read back, and atomic replacement on failure.
#include "image_output.h"

#include <png.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <gtest/gtest.h>
#include <half.h>

#include "input_error.h"
#include "temp_dir.h"

namespace fs = std::filesystem;
using rt::encodeSrgb8;
using rt::Framebuffer;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

std::vector<char> readBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void writeText(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

std::set<std::string> entries(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

uint32_t bitsOf(float f) {
  uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

// Known values: the interesting ones first, then a deterministic spread.
Framebuffer sampleImage(int w, int h) {
  Framebuffer fb(w, h);
  const float special[] = {0.0f,  1.0f,       0.5f,   0.18f, -0.25f, 2.0f,  kNaN, kInf,
                           -kInf, 0.0031308f, 0.001f, -0.0f, 1e-30f, 1e30f, 0.7f};
  const size_t nSpecial = sizeof special / sizeof special[0];
  uint32_t state = 12345u;
  for (size_t i = 0; i < fb.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const size_t k = 3 * i + size_t(c);
      state = state * 1664525u + 1013904223u;
      fb.pixels[i][c] = k < nSpecial ? special[k] : float(state >> 8) / float(1u << 24) * 1.2f;
    }
  return fb;
}

// Noise compresses badly, so the encoded file is large enough to cut off at several points.
Framebuffer noiseImage(int w, int h) {
  Framebuffer fb(w, h);
  uint32_t state = 987654321u;
  for (auto& p : fb.pixels)
    for (int c = 0; c < 3; ++c) {
      state = state * 1664525u + 1013904223u;
      p[c] = float(state >> 8) / float(1u << 24);
    }
  return fb;
}

class ImageOutputTest : public ::testing::Test {
 protected:
  const rt::test::TempDir tmp_{"rt_image_output_test"};
  const fs::path dir_ = tmp_.path();
};

// ---- encodeSrgb8 ----

TEST(EncodeSrgb8, HandComputedValues) {
  EXPECT_EQ(encodeSrgb8(0.0f), 0);
  EXPECT_EQ(encodeSrgb8(1.0f), 255);
  EXPECT_EQ(encodeSrgb8(0.5f), 188);   // 1.055·0.5^(1/2.4) − 0.055 = 0.73536 → 187.52
  EXPECT_EQ(encodeSrgb8(0.18f), 118);  // 0.46137 → 117.65
  EXPECT_EQ(encodeSrgb8(0.7f), 218);   // 0.85431 → 217.85
}

TEST(EncodeSrgb8, LinearSegmentAndBoundary) {
  EXPECT_EQ(encodeSrgb8(0.0031308f), 10);  // 12.92·x = 0.040450 → 10.31 on both sides
  EXPECT_EQ(encodeSrgb8(0.0031307f), 10);
  EXPECT_EQ(encodeSrgb8(0.0031309f), 10);
  EXPECT_EQ(encodeSrgb8(0.001f), 3);   // linear: 3.29; the power curve would give 1
  EXPECT_EQ(encodeSrgb8(0.0001f), 0);  // 0.33
  EXPECT_EQ(encodeSrgb8(0.0002f), 1);  // 0.66
}

// The table encoder against the formula: every 257th float in [0, 1], and 64 floats on each
// side of every point where the code steps up (found here by scanning, not from the table).
TEST(EncodeSrgb8, TableEncoderEqualsTheFormulaEverywhere) {
  const auto at = [](uint32_t bits) {
    float f;
    std::memcpy(&f, &bits, sizeof f);
    return f;
  };
  const uint32_t one = 0x3f800000u;
  size_t checked = 0, mismatches = 0;
  for (uint32_t b = 0; b <= one; b += 257, ++checked)
    if (rt::encodeSrgb8Fast(at(b)) != encodeSrgb8(at(b))) ++mismatches;
  // Steps: bisect each code's first float independently of the encoder's table.
  int steps = 0;
  for (int k = 0; k < 255; ++k) {
    uint32_t lo = 0, hi = one;
    while (hi - lo > 1) {
      const uint32_t mid = lo + (hi - lo) / 2;
      (encodeSrgb8(at(mid)) > k ? hi : lo) = mid;
    }
    ++steps;
    for (uint32_t b = hi - 64; b <= hi + 64; ++b, ++checked)
      if (rt::encodeSrgb8Fast(at(b)) != encodeSrgb8(at(b))) ++mismatches;
  }
  for (float f : {-1.0f, -0.0f, 1.0f, 2.0f, std::numeric_limits<float>::infinity(),
                  -std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN(),
                  std::numeric_limits<float>::denorm_min()}) {
    ++checked;
    if (rt::encodeSrgb8Fast(f) != encodeSrgb8(f)) ++mismatches;
  }
  EXPECT_EQ(steps, 255);
  EXPECT_GT(checked, size_t(4'000'000));
  EXPECT_EQ(mismatches, 0u);
}

TEST(EncodeSrgb8, ClampsAndNonFinite) {
  EXPECT_EQ(encodeSrgb8(-0.5f), 0);
  EXPECT_EQ(encodeSrgb8(-0.0f), 0);
  EXPECT_EQ(encodeSrgb8(2.0f), 255);
  EXPECT_EQ(encodeSrgb8(kNaN), 0);
  EXPECT_EQ(encodeSrgb8(-kNaN), 0);
  EXPECT_EQ(encodeSrgb8(kInf), 255);
  EXPECT_EQ(encodeSrgb8(-kInf), 0);
}

TEST(EncodeSrgb8, InvertsTheDecodingCurveAtEveryCode) {
  for (int k = 0; k < 256; ++k) {
    const double s = k / 255.0;
    const double linear = s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
    EXPECT_EQ(encodeSrgb8(float(linear)), k) << "code " << k;
  }
}

// ---- imageFormatFor ----

TEST(ImageFormatFor, KnownExtensionsAnyCase) {
  EXPECT_EQ(rt::imageFormatFor("out.png"), rt::ImageFormat::Png);
  EXPECT_EQ(rt::imageFormatFor("dir/out.PNG"), rt::ImageFormat::Png);
  EXPECT_EQ(rt::imageFormatFor("out.exr"), rt::ImageFormat::Exr);
  EXPECT_EQ(rt::imageFormatFor("/a/b.c/out.ExR"), rt::ImageFormat::Exr);
}

TEST(ImageFormatFor, RejectsOthersWithInputError) {
  EXPECT_THROW(rt::imageFormatFor("out.jpg"), rt::InputError);
  EXPECT_THROW(rt::imageFormatFor("out"), rt::InputError);
  EXPECT_THROW(rt::imageFormatFor("out.png.bak"), rt::InputError);
  EXPECT_THROW(rt::imageFormatFor("dir.png/out"), rt::InputError);
  try {
    rt::imageFormatFor("picture.tiff");
    FAIL() << "no exception";
  } catch (const rt::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("picture.tiff"), std::string::npos) << e.what();
  }
}

// ---- PNG ----

TEST_F(ImageOutputTest, PngRoundTripMatchesEncodeSrgb8) {
  const Framebuffer fb = sampleImage(7, 5);  // odd sizes catch stride mistakes
  const fs::path p = dir_ / "round.png";
  rt::writeImage(p, fb);

  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_file(&img, p.c_str())) << img.message;
  EXPECT_EQ(img.width, 7u);
  EXPECT_EQ(img.height, 5u);
  img.format = PNG_FORMAT_RGB;
  std::vector<uint8_t> bytes(PNG_IMAGE_SIZE(img));
  ASSERT_TRUE(png_image_finish_read(&img, nullptr, bytes.data(), 0, nullptr)) << img.message;
  ASSERT_EQ(bytes.size(), 7u * 5u * 3u);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 7; ++x)
      for (int c = 0; c < 3; ++c)
        EXPECT_EQ(bytes[size_t((y * 7 + x) * 3 + c)], encodeSrgb8(fb.at(x, y)[c]))
            << "pixel " << x << "," << y << " channel " << c;
}

TEST_F(ImageOutputTest, PngIs8BitRgbWithSrgbChunkAndNoTimestamp) {
  const fs::path p = dir_ / "chunks.png";
  rt::writeImage(p, sampleImage(4, 3));
  const std::vector<char> b = readBytes(p);
  ASSERT_GT(b.size(), 8u);
  ASSERT_EQ(std::memcmp(b.data(), "\x89PNG\r\n\x1a\n", 8), 0);
  std::vector<std::string> types;
  size_t pos = 8;
  while (pos + 8 <= b.size()) {
    const auto u = [&](size_t i) { return uint32_t(uint8_t(b[i])); };
    const uint32_t len = u(pos) << 24 | u(pos + 1) << 16 | u(pos + 2) << 8 | u(pos + 3);
    const std::string type(b.data() + pos + 4, 4);
    if (type == "IHDR") {
      EXPECT_EQ(uint8_t(b[pos + 8 + 8]), 8) << "bit depth";
      EXPECT_EQ(uint8_t(b[pos + 8 + 9]), 2) << "colour type RGB";
    }
    types.push_back(type);
    pos += 12 + len;
  }
  EXPECT_EQ(pos, b.size());
  ASSERT_FALSE(types.empty());
  EXPECT_EQ(types.front(), "IHDR");
  EXPECT_EQ(types.back(), "IEND");
  const std::set<std::string> seen(types.begin(), types.end());
  EXPECT_TRUE(seen.count("sRGB"));
  EXPECT_FALSE(seen.count("tIME"));
  EXPECT_FALSE(seen.count("tEXt") || seen.count("zTXt") || seen.count("iTXt"));
}

// ---- EXR ----

struct ExrData {
  Imf::PixelType type[3];
  Imf::Compression compression;
  std::set<std::string> attributes;
  int width = 0, height = 0;
  std::vector<float> f[3];
  std::vector<half> h[3];
};

ExrData readExr(const fs::path& p, Imf::PixelType as) {
  Imf::InputFile file(p.c_str());
  ExrData d;
  const Imath::Box2i dw = file.header().dataWindow();
  d.width = dw.max.x - dw.min.x + 1;
  d.height = dw.max.y - dw.min.y + 1;
  d.compression = file.header().compression();
  for (auto it = file.header().begin(); it != file.header().end(); ++it)
    d.attributes.insert(it.name());
  const char* names[3] = {"R", "G", "B"};
  Imf::FrameBuffer fb;
  const size_t n = size_t(d.width) * size_t(d.height);
  for (int c = 0; c < 3; ++c) {
    const Imf::Channel* ch = file.header().channels().findChannel(names[c]);
    d.type[c] = ch ? ch->type : Imf::NUM_PIXELTYPES;
    char* base;
    size_t xs;
    if (as == Imf::FLOAT) {
      d.f[c].assign(n, -1.0f);
      base = reinterpret_cast<char*>(d.f[c].data());
      xs = sizeof(float);
    } else {
      d.h[c].assign(n, half(-1.0f));
      base = reinterpret_cast<char*>(d.h[c].data());
      xs = sizeof(half);
    }
    base -= (size_t(dw.min.x) + size_t(dw.min.y) * size_t(d.width)) * xs;
    fb.insert(names[c], Imf::Slice(as, base, xs, xs * size_t(d.width)));
  }
  file.setFrameBuffer(fb);
  file.readPixels(dw.min.y, dw.max.y);
  return d;
}

// Only the attributes every EXR must have: nothing dated, nothing that differs between runs.
const std::set<std::string> kRequiredAttributes = {
    "channels",  "compression",      "dataWindow",         "displayWindow",
    "lineOrder", "pixelAspectRatio", "screenWindowCenter", "screenWindowWidth"};

TEST_F(ImageOutputTest, ExrFloatRoundTripIsBitIdentical) {
  const Framebuffer fb = sampleImage(6, 4);
  const fs::path p = dir_ / "round.exr";
  rt::writeImage(p, fb);
  const ExrData d = readExr(p, Imf::FLOAT);
  ASSERT_EQ(d.width, 6);
  ASSERT_EQ(d.height, 4);
  EXPECT_EQ(d.compression, Imf::ZIP_COMPRESSION);
  EXPECT_EQ(d.attributes, kRequiredAttributes);
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(d.type[c], Imf::FLOAT) << "channel " << c;
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 6; ++x)
        EXPECT_EQ(bitsOf(d.f[c][size_t(y * 6 + x)]), bitsOf(fb.at(x, y)[c]))
            << "pixel " << x << "," << y << " channel " << c;
  }
}

TEST_F(ImageOutputTest, ExrHalfRoundTripEqualsHalfOfValue) {
  Framebuffer fb = sampleImage(5, 3);
  fb.at(4, 2) = rt::Color(1e5f, 6.1e-5f, 3e-8f);  // overflow to inf, near-denormal, denormal
  const fs::path p = dir_ / "half.exr";
  rt::writeImage(p, fb, rt::ImageWriteOptions{.exrHalf = true});
  const ExrData d = readExr(p, Imf::HALF);
  ASSERT_EQ(d.width, 5);
  ASSERT_EQ(d.height, 3);
  EXPECT_EQ(d.compression, Imf::ZIP_COMPRESSION);
  EXPECT_EQ(d.attributes, kRequiredAttributes);
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(d.type[c], Imf::HALF) << "channel " << c;
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 5; ++x)
        EXPECT_EQ(d.h[c][size_t(y * 5 + x)].bits(), half(fb.at(x, y)[c]).bits())
            << "pixel " << x << "," << y << " channel " << c;
  }
}

// ---- determinism ----

TEST_F(ImageOutputTest, SameFramebufferGivesSameBytes) {
  const Framebuffer fb = sampleImage(9, 8);
  for (const char* ext : {".png", ".exr"}) {
    for (bool useHalf : {false, true}) {
      const fs::path a = dir_ / (std::string("a") + ext), b = dir_ / (std::string("b") + ext);
      rt::writeImage(a, fb, {.exrHalf = useHalf});
      rt::writeImage(b, fb, {.exrHalf = useHalf});
      const std::vector<char> first = readBytes(a);
      ASSERT_FALSE(first.empty());
      EXPECT_EQ(first, readBytes(b)) << ext << " half=" << useHalf;
      rt::writeImage(a, fb, {.exrHalf = useHalf});  // rewriting in place changes nothing either
      EXPECT_EQ(first, readBytes(a)) << ext << " half=" << useHalf;
    }
  }
}

// The EXR's ZIP chunks (16 lines each) are compressed on `threads` threads and written in order:
// the same bytes on one thread as on several, here over 13 chunks and a short last one, with
// and without AOV channels.
TEST_F(ImageOutputTest, ExrBytesDoNotDependOnCompressionThreads) {
  const Framebuffer fb = sampleImage(37, 200);
  rt::AovBuffers aovs;
  aovs.selection.z = aovs.selection.id = true;
  aovs.width = fb.width;
  aovs.height = fb.height;
  aovs.pixels.resize(size_t(fb.width) * size_t(fb.height));
  for (size_t i = 0; i < aovs.pixels.size(); ++i) {
    aovs.pixels[i].z = 0.25f * float(i % 97);
    aovs.pixels[i].id = uint32_t(i / 7);
  }
  // One thread again at the end, whatever happens: a forked death test must not inherit a
  // pool whose threads it does not have.
  struct OneThreadAfter {
    fs::path p;
    Framebuffer fb;
    ~OneThreadAfter() { rt::writeImage(p, fb, {.threads = 1}); }
  } reset{dir_ / "reset.exr", fb};
  const std::array<const rt::AovBuffers*, 2> choices{nullptr, &aovs};
  for (const rt::AovBuffers* withAovs : choices) {
    std::vector<char> oneThread;
    for (const unsigned threads : {1u, 2u, 5u}) {
      const fs::path p = dir_ / ("threads" + std::to_string(threads) + ".exr");
      rt::writeImage(p, fb, {.aovs = withAovs, .threads = threads});
      const std::vector<char> bytes = readBytes(p);
      ASSERT_GT(bytes.size(), 1000u);
      if (threads == 1)
        oneThread = bytes;
      else
        EXPECT_EQ(bytes, oneThread) << threads << " threads, AOVs " << (withAovs != nullptr);
    }
    const ExrData d = readExr(dir_ / "threads5.exr", Imf::FLOAT);
    for (int y : {0, 15, 16, 199})
      for (int c = 0; c < 3; ++c)
        EXPECT_EQ(bitsOf(d.f[c][size_t(y * 37 + 5)]), bitsOf(fb.at(5, y)[c])) << y << " " << c;
  }
}

TEST_F(ImageOutputTest, DifferentFramebuffersGiveDifferentBytes) {
  // Guards the determinism test against a writer that ignores its input.
  Framebuffer fb = sampleImage(9, 8);
  for (const char* ext : {".png", ".exr"}) {
    const fs::path a = dir_ / (std::string("a") + ext), b = dir_ / (std::string("b") + ext);
    rt::writeImage(a, fb);
    Framebuffer other = fb;
    other.at(3, 3) = rt::Color(0.9f, 0.1f, 0.4f);
    rt::writeImage(b, other);
    EXPECT_NE(readBytes(a), readBytes(b)) << ext;
  }
}

// ---- files and directories ----

TEST_F(ImageOutputTest, CreatesMissingParentDirectories) {
  const fs::path p = dir_ / "x" / "y" / "z" / "deep.png";
  rt::writeImage(p, sampleImage(2, 2));
  EXPECT_TRUE(fs::is_regular_file(p));
  EXPECT_EQ(entries(p.parent_path()), std::set<std::string>{"deep.png"});
}

TEST_F(ImageOutputTest, WritesRelativePathWithoutDirectory) {
  const fs::path old = fs::current_path();
  fs::current_path(dir_);
  EXPECT_NO_THROW(rt::writeImage("plain.exr", sampleImage(2, 2)));
  fs::current_path(old);
  EXPECT_TRUE(fs::is_regular_file(dir_ / "plain.exr"));
  EXPECT_EQ(entries(dir_), std::set<std::string>{"plain.exr"});
}

TEST_F(ImageOutputTest, ReplacesAnExistingFile) {
  const fs::path p = dir_ / "img.png", ref = dir_ / "ref.png";
  writeText(p, "old contents");
  const Framebuffer fb = sampleImage(3, 3);
  rt::writeImage(p, fb);
  rt::writeImage(ref, fb);
  EXPECT_EQ(readBytes(p), readBytes(ref));
  EXPECT_EQ(entries(dir_), (std::set<std::string>{"img.png", "ref.png"}));
}

TEST_F(ImageOutputTest, PermissionsFollowTheUmask) {
  const mode_t saved = ::umask(022);
  rt::writeImage(dir_ / "a.png", sampleImage(2, 2));
  ::umask(027);
  rt::writeImage(dir_ / "b.exr", sampleImage(2, 2));
  ::umask(saved);
  struct stat st;
  ASSERT_EQ(::stat((dir_ / "a.png").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u);
  ASSERT_EQ(::stat((dir_ / "b.exr").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
}

// ---- failures leave nothing behind ----

TEST_F(ImageOutputTest, ParentIsARegularFileThrowsAndLeavesNothing) {
  writeText(dir_ / "blocker", "not a directory");
  for (const fs::path& p : {dir_ / "blocker" / "out.png", dir_ / "blocker" / "sub" / "out.exr"}) {
    try {
      rt::writeImage(p, sampleImage(2, 2));
      FAIL() << "no exception for " << p;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(entries(dir_), std::set<std::string>{"blocker"});
  const std::vector<char> b = readBytes(dir_ / "blocker");
  EXPECT_EQ(std::string(b.begin(), b.end()), "not a directory");
}

TEST_F(ImageOutputTest, TargetIsADirectoryThrowsAndLeavesItAlone) {
  fs::create_directory(dir_ / "taken.png");
  writeText(dir_ / "taken.png" / "inside", "keep");
  EXPECT_THROW(rt::writeImage(dir_ / "taken.png", sampleImage(2, 2)), std::runtime_error);
  EXPECT_TRUE(fs::is_directory(dir_ / "taken.png"));
  EXPECT_EQ(entries(dir_), std::set<std::string>{"taken.png"});
  EXPECT_EQ(entries(dir_ / "taken.png"), std::set<std::string>{"inside"});
}

TEST_F(ImageOutputTest, UnwritableDirectoryThrows) {
  // Permission bits do not stop root, but nobody can create files in /proc.
  if (!fs::is_directory("/proc/self")) GTEST_SKIP() << "no /proc";
  const fs::path p = "/proc/self/rt_image_output_test.png";
  try {
    rt::writeImage(p, sampleImage(2, 2));
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(p));
}

TEST_F(ImageOutputTest, InvalidFramebufferThrowsAndKeepsOldFile) {
  const fs::path p = dir_ / "keep.exr";
  writeText(p, "old image");
  Framebuffer wrongSize(4, 4);
  wrongSize.pixels.pop_back();
  Framebuffer empty;
  Framebuffer negative;
  negative.width = -2;
  negative.height = -3;
  negative.pixels.resize(6);
  for (const Framebuffer* fb : {&wrongSize, &empty, &negative}) {
    EXPECT_THROW(rt::writeImage(p, *fb), std::invalid_argument);
    EXPECT_THROW(rt::writeImage(dir_ / "new" / "fresh.png", *fb), std::invalid_argument);
  }
  const std::vector<char> b = readBytes(p);
  EXPECT_EQ(std::string(b.begin(), b.end()), "old image");
  EXPECT_EQ(entries(dir_), std::set<std::string>{"keep.exr"});  // not even "new" was created
}

TEST_F(ImageOutputTest, UnsupportedExtensionThrowsAndKeepsOldFile) {
  const fs::path p = dir_ / "keep.jpg";
  writeText(p, "old image");
  EXPECT_THROW(rt::writeImage(p, sampleImage(2, 2)), rt::InputError);
  EXPECT_THROW(rt::writeImage(dir_ / "new" / "fresh.tga", sampleImage(2, 2)), rt::InputError);
  const std::vector<char> b = readBytes(p);
  EXPECT_EQ(std::string(b.begin(), b.end()), "old image");
  EXPECT_EQ(entries(dir_), std::set<std::string>{"keep.jpg"});
}

// Caps the size of files this process may write, so writes fail part-way as on a full disk.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    oldHandler_ = std::signal(SIGXFSZ, SIG_IGN);  // get EFBIG instead of being killed
    ::getrlimit(RLIMIT_FSIZE, &old_);
    rlimit lim = old_;
    lim.rlim_cur = bytes;
    ok_ = ::setrlimit(RLIMIT_FSIZE, &lim) == 0;
  }
  ~FileSizeLimit() {
    ::setrlimit(RLIMIT_FSIZE, &old_);
    std::signal(SIGXFSZ, oldHandler_);
  }
  bool ok() const { return ok_; }

 private:
  rlimit old_{};
  void (*oldHandler_)(int) = nullptr;
  bool ok_ = false;
};

// Writes `image` to `target` with every file capped at 100 bytes, so the write that passes the
// cap raises SIGXFSZ, whose handler raises SIGTERM: a signal that ends the process mid-write.
[[noreturn]] void writeUntilTerminated(const fs::path& target, const Framebuffer& image) {
  std::signal(SIGXFSZ, [](int) { std::raise(SIGTERM); });
  rlimit lim{};
  ::getrlimit(RLIMIT_FSIZE, &lim);
  lim.rlim_cur = 100;
  if (::setrlimit(RLIMIT_FSIZE, &lim) != 0) std::_Exit(3);
  rt::writeImage(target, image);
  std::_Exit(0);  // not reached: the cap is far below the image's size
}

// SIGTERM (as SIGINT and SIGHUP) arriving while an image is written unlinks the temporary file
// before the process dies by that signal: the old image stays, and nothing else is left. In a
// forked child (the default death test style), which shares this test's folder.
TEST_F(ImageOutputTest, SignalMidWriteRemovesTheTemporary) {
  for (const char* name : {"img.png", "img.exr"}) {
    const fs::path target = dir_ / name;
    writeText(target, "previous");
    EXPECT_EXIT(writeUntilTerminated(target, noiseImage(48, 40)),
                ::testing::KilledBySignal(SIGTERM), "")
        << name;
    const std::vector<char> now = readBytes(target);
    EXPECT_EQ(std::string(now.begin(), now.end()), "previous") << name;
    EXPECT_EQ(entries(dir_), std::set<std::string>{name}) << name;
    fs::remove(target);
  }
}

TEST_F(ImageOutputTest, FailureMidWriteKeepsOldFileAndLeavesNoTemporary) {
  const Framebuffer fb = noiseImage(48, 40);
  struct Case {
    const char* name;
    rt::ImageWriteOptions options;
  };
  for (const Case& c : {Case{"img.png", {}}, Case{"img.exr", {}}, Case{"half.exr", {true}}}) {
    const fs::path ref = dir_ / (std::string("ref-") + c.name);
    rt::writeImage(ref, fb, c.options);
    const std::vector<char> full = readBytes(ref);
    ASSERT_GT(full.size(), 2000u) << c.name;

    const fs::path target = dir_ / c.name;
    writeText(target, "previous");
    // Cut off at the start, early, in the middle, and one byte short of the end.
    for (rlim_t limit : {rlim_t(0), rlim_t(40), rlim_t(full.size() / 2), rlim_t(full.size() - 1)}) {
      bool threw = false;
      {
        FileSizeLimit cap(limit);
        ASSERT_TRUE(cap.ok());
        try {
          rt::writeImage(target, fb, c.options);
        } catch (const std::runtime_error& e) {
          threw = true;
          EXPECT_NE(std::string(e.what()).find(target.string()), std::string::npos) << e.what();
        }
      }
      EXPECT_TRUE(threw) << c.name << " limit " << limit;
      const std::vector<char> now = readBytes(target);
      EXPECT_EQ(std::string(now.begin(), now.end()), "previous") << c.name << " limit " << limit;
      EXPECT_EQ(entries(dir_), (std::set<std::string>{ref.filename().string(), c.name}))
          << c.name << " limit " << limit;
    }
    // Exactly enough room succeeds, and gives the same bytes.
    {
      FileSizeLimit cap(full.size());
      ASSERT_TRUE(cap.ok());
      EXPECT_NO_THROW(rt::writeImage(target, fb, c.options)) << c.name;
    }
    EXPECT_EQ(readBytes(target), full) << c.name;
    fs::remove(ref);
    fs::remove(target);
  }
}

}  // namespace
