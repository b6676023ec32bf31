#include "image_output.h"

#include <png.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include <Iex.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfOutputFile.h>
#include <ImfThreading.h>
#include <half.h>

#include "input_error.h"
#include "output_target.h"

namespace rt {

namespace fs = std::filesystem;

// The EXR slices point straight into the pixel array, which needs tightly packed RGB floats.
static_assert(sizeof(Color) == 3 * sizeof(float));

ImageFormat imageFormatFor(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  if (ext == ".png") return ImageFormat::Png;
  if (ext == ".exr") return ImageFormat::Exr;
  throw InputError("unsupported output format for '" + path.string() +
                   "': the extension must be .png or .exr");
}

uint8_t encodeSrgb8(float linear) {
  // NaN fails every comparison, so test for it first; infinities fall into the clamps.
  if (std::isnan(linear) || linear <= 0.0f) return 0;
  if (linear >= 1.0f) return 255;
  // Double precision so values near a rounding boundary encode the same as the exact curve.
  const double x = linear;
  const double v = x < 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
  return uint8_t(std::clamp(std::floor(v * 255.0 + 0.5), 0.0, 255.0));
}

namespace {

// thresholds[k] is the smallest positive float that encodes to k + 1 or more; +inf past the last,
// which stops a code at 255. first[b]: the codes below the floats whose bit patterns share b as
// their top 16 bits (the sign, the exponent and 7 bits of the fraction), that is the thresholds at
// or below the smallest of them. A float's code is first[its top bits] plus the thresholds it
// passes within its bucket: at most two, since the curve rises by less than one code across a
// bucket (checked here).
struct SrgbSteps {
  static constexpr uint32_t kOne = 0x3f800000u;  // 1.0f: the buckets below it
  std::array<float, 256> thresholds;
  std::array<uint8_t, (kOne >> 16)> first;
  SrgbSteps() {
    for (int k = 0; k < 255; ++k) {
      // Positive floats order as their bit patterns: bisect on those, between 0 and 1.
      uint32_t lo = 0, hi = kOne;  // encode(lo) <= k < encode(hi)
      while (hi - lo > 1) {
        const uint32_t mid = lo + (hi - lo) / 2;
        (encodeSrgb8(std::bit_cast<float>(mid)) > k ? hi : lo) = mid;
      }
      thresholds[size_t(k)] = std::bit_cast<float>(hi);
    }
    thresholds[255] = std::numeric_limits<float>::infinity();
    const auto count = [&](float f) {
      return std::upper_bound(thresholds.begin(), thresholds.begin() + 255, f) - thresholds.begin();
    };
    for (uint32_t b = 0; b < first.size(); ++b) {
      const float low = std::bit_cast<float>(b << 16),
                  high = std::bit_cast<float>((b << 16) | 0xffffu);
      first[b] = uint8_t(count(low));
      if (count(high) - count(low) > 2)
        throw std::logic_error("sRGB table: a bucket spans 3 codes");
    }
  }
  uint8_t encode(float linear) const {
    if (!(linear > 0.0f)) return 0;  // NaN too
    if (linear >= 1.0f) return 255;
    unsigned code = first[std::bit_cast<uint32_t>(linear) >> 16];
    code += unsigned(thresholds[code] <= linear);
    code += unsigned(thresholds[code] <= linear);
    return uint8_t(code);
  }
};

const SrgbSteps& srgbSteps() {
  static const SrgbSteps steps;
  return steps;
}

}  // namespace

uint8_t encodeSrgb8Fast(float linear) { return srgbSteps().encode(linear); }

namespace {

// A file descriptor with a position and the first errno of a failed write, so a short write
// (full disk, file size limit) is detected even where the library swallows the exception.
struct FdSink {
  int fd = -1;
  int error = 0;
};

bool sinkWrite(FdSink* sink, const void* data, size_t size) noexcept {
  const int err = writeAll(sink->fd, data, size);
  if (err != 0 && sink->error == 0) sink->error = err;
  return err == 0;
}

// ---- PNG ----
// Everything libpng touches lives in these C-style functions with only trivially destructible
// locals, because libpng reports errors by longjmp.

struct PngErrorState {
  char message[256];
};

void pngError(png_structp png, png_const_charp message) {
  auto* state = static_cast<PngErrorState*>(png_get_error_ptr(png));
  std::snprintf(state->message, sizeof state->message, "%s", message ? message : "libpng error");
  png_longjmp(png, 1);
}

void pngWarning(png_structp, png_const_charp) {}  // warnings do not make the file wrong

void pngWrite(png_structp png, png_bytep data, png_size_t length) {
  auto* sink = static_cast<FdSink*>(png_get_io_ptr(png));
  if (!sinkWrite(sink, data, length)) png_error(png, "write failed");
}

void pngFlush(png_structp) {}  // the sink is unbuffered

struct PngHandles {
  png_structp png = nullptr;
  png_infop info = nullptr;
};

// Encodes 8-bit RGB rows; returns false with state->message set on any libpng error.
bool writePngRows(FdSink* sink, png_bytep* rows, png_uint_32 width, png_uint_32 height,
                  PngErrorState* state, PngHandles* h) {
  h->png = png_create_write_struct(PNG_LIBPNG_VER_STRING, state, pngError, pngWarning);
  if (!h->png) {
    std::snprintf(state->message, sizeof state->message, "cannot create the PNG writer");
    return false;
  }
  h->info = png_create_info_struct(h->png);
  if (!h->info) {
    std::snprintf(state->message, sizeof state->message, "cannot create the PNG info");
    return false;
  }
  if (setjmp(png_jmpbuf(h->png))) return false;
  png_set_write_fn(h->png, sink, pngWrite, pngFlush);
  png_set_IHDR(h->png, h->info, width, height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  // Each row filtered by Sub, deflated at level 4: on three renders (bench/results/
  // png_encoding.md) about three times quicker than libpng's defaults (every filter tried on
  // every row, level 6), for files 4-9% larger.
  png_set_filter(h->png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_set_compression_level(h->png, 4);
  png_set_sRGB_gAMA_and_cHRM(h->png, h->info, PNG_sRGB_INTENT_PERCEPTUAL);
  png_write_info(h->png, h->info);
  png_write_image(h->png, rows);
  png_write_end(h->png, nullptr);
  return true;
}

void writePng(FdSink& sink, const Framebuffer& image) {
  const size_t w = size_t(image.width), h = size_t(image.height);
  std::vector<uint8_t> bytes(w * h * 3);
  const SrgbSteps& steps = srgbSteps();
  for (size_t i = 0; i < w * h; ++i) {
    const Color& c = image.pixels[i];
    bytes[3 * i + 0] = steps.encode(c.r);
    bytes[3 * i + 1] = steps.encode(c.g);
    bytes[3 * i + 2] = steps.encode(c.b);
  }
  std::vector<png_bytep> rows(h);
  for (size_t y = 0; y < h; ++y) rows[y] = bytes.data() + y * w * 3;

  PngErrorState state{};
  PngHandles handles;
  const bool ok =
      writePngRows(&sink, rows.data(), png_uint_32(w), png_uint_32(h), &state, &handles);
  png_destroy_write_struct(&handles.png, &handles.info);
  if (!ok) throw std::runtime_error(state.message);
}

// ---- OpenEXR ----

class FdOStream : public Imf::OStream {
 public:
  FdOStream(FdSink& sink, const std::string& name) : Imf::OStream(name.c_str()), sink_(sink) {}

  void write(const char c[], int n) override {
    if (n < 0 || !sinkWrite(&sink_, c, size_t(n))) throw Iex::IoExc("write failed");
  }
  uint64_t tellp() override {
    const off_t pos = ::lseek(sink_.fd, 0, SEEK_CUR);
    if (pos < 0) fail();
    return uint64_t(pos);
  }
  void seekp(uint64_t pos) override {
    if (::lseek(sink_.fd, off_t(pos), SEEK_SET) < 0) fail();
  }

 private:
  [[noreturn]] void fail() {
    if (sink_.error == 0) sink_.error = errno;
    throw Iex::IoExc("seek failed");
  }
  FdSink& sink_;
};

// The selected first-hit channels, read in place from the AOV pixels (OpenEXR sorts channels by
// name).
void addAovChannels(const AovBuffers& aovs, Imf::Header& header, Imf::FrameBuffer& fb) {
  char* base = const_cast<char*>(reinterpret_cast<const char*>(aovs.pixels.data()));
  const size_t xs = sizeof(PixelAov), ys = xs * size_t(aovs.width);
  const auto add = [&](const char* name, Imf::PixelType type, size_t offset) {
    header.channels().insert(name, Imf::Channel(type));
    fb.insert(name, Imf::Slice(type, base + offset, xs, ys));
  };
  if (aovs.selection.z) add("Z", Imf::FLOAT, offsetof(PixelAov, z));
  if (aovs.selection.normal) {
    add("N.X", Imf::FLOAT, offsetof(PixelAov, normal) + 0 * sizeof(float));
    add("N.Y", Imf::FLOAT, offsetof(PixelAov, normal) + 1 * sizeof(float));
    add("N.Z", Imf::FLOAT, offsetof(PixelAov, normal) + 2 * sizeof(float));
  }
  if (aovs.selection.albedo) {
    add("albedo.R", Imf::FLOAT, offsetof(PixelAov, albedo) + 0 * sizeof(float));
    add("albedo.G", Imf::FLOAT, offsetof(PixelAov, albedo) + 1 * sizeof(float));
    add("albedo.B", Imf::FLOAT, offsetof(PixelAov, albedo) + 2 * sizeof(float));
  }
  if (aovs.selection.id) add("id", Imf::UINT, offsetof(PixelAov, id));
}

// The line buffers of an EXR written on several threads, at most: OpenEXR keeps two per thread,
// each its 16 lines, ZIP's output and zlib's scratch (about 3 x 16 lines).
constexpr uint64_t kExrThreadBuffers = uint64_t(16) << 20;

// OpenEXR's thread pool for `header`'s file: up to `threads`, no more than it has chunks or than
// kExrThreadBuffers holds; 0 (the calling thread alone, one buffer) below two. Resized only when
// that changes.
int exrThreads(unsigned threads, const Imf::Header& header) {
  uint64_t bytesPerPixel = 0;
  for (auto c = header.channels().begin(); c != header.channels().end(); ++c)
    bytesPerPixel += c.channel().type == Imf::HALF ? 2 : 4;
  const Imath::Box2i& window = header.dataWindow();
  const uint64_t width = uint64_t(window.max.x - window.min.x + 1);
  const uint64_t chunks = (uint64_t(window.max.y - window.min.y + 1) + 15) / 16;
  const uint64_t perThread = 2 * 3 * 16 * std::max<uint64_t>(width * bytesPerPixel, 1);
  const uint64_t n = std::min({uint64_t(threads), chunks, kExrThreadBuffers / perThread});
  const int count = n >= 2 ? int(n) : 0;
  if (Imf::globalThreadCount() != count) Imf::setGlobalThreadCount(count);
  return count;
}

void writeExr(FdSink& sink, const std::string& name, const Framebuffer& image, bool half,
              const AovBuffers* aovs, unsigned threads) {
  const int w = image.width, h = image.height;
  // The default header holds only the required attributes: no capture date or other timestamp.
  Imf::Header header(w, h);
  header.compression() = Imf::ZIP_COMPRESSION;
  const Imf::PixelType type = half ? Imf::HALF : Imf::FLOAT;
  header.channels().insert("R", Imf::Channel(type));
  header.channels().insert("G", Imf::Channel(type));
  header.channels().insert("B", Imf::Channel(type));

  Imf::FrameBuffer fb;
  std::vector<::half> halves;
  if (half) {
    halves.resize(image.pixels.size() * 3);
    for (size_t i = 0; i < image.pixels.size(); ++i)
      for (int c = 0; c < 3; ++c) halves[3 * i + size_t(c)] = ::half(image.pixels[i][c]);
    char* base = reinterpret_cast<char*>(halves.data());
    const size_t xs = 3 * sizeof(::half), ys = xs * size_t(w);
    fb.insert("R", Imf::Slice(Imf::HALF, base, xs, ys));
    fb.insert("G", Imf::Slice(Imf::HALF, base + sizeof(::half), xs, ys));
    fb.insert("B", Imf::Slice(Imf::HALF, base + 2 * sizeof(::half), xs, ys));
  } else {
    // OpenEXR's Slice takes a non-const pointer but only reads from it when writing.
    char* base = const_cast<char*>(reinterpret_cast<const char*>(image.pixels.data()));
    const size_t xs = sizeof(Color), ys = xs * size_t(w);
    fb.insert("R", Imf::Slice(Imf::FLOAT, base, xs, ys));
    fb.insert("G", Imf::Slice(Imf::FLOAT, base + sizeof(float), xs, ys));
    fb.insert("B", Imf::Slice(Imf::FLOAT, base + 2 * sizeof(float), xs, ys));
  }

  if (aovs) addAovChannels(*aovs, header, fb);

  FdOStream stream(sink, name);
  // The destructor writes the line offset table and swallows errors; sink.error catches those.
  // Its ZIP chunks (16 lines each) are compressed in parallel: the zlib work was 22-29% of a
  // 640x480 render's whole process on one thread.
  Imf::OutputFile file(stream, header, exrThreads(threads, header));
  file.setFrameBuffer(fb);
  file.writePixels(h);
}

std::string errnoText(int err) { return std::error_code(err, std::generic_category()).message(); }

// Before anything is created: the format and a framebuffer consistent with its size.
void checkImage(const fs::path& path, const Framebuffer& image, const ImageWriteOptions& options) {
  imageFormatFor(path);
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != size_t(image.width) * size_t(image.height))
    throw std::invalid_argument("cannot write " + path.string() + ": framebuffer is " +
                                std::to_string(image.width) + "x" + std::to_string(image.height) +
                                " but holds " + std::to_string(image.pixels.size()) + " pixels");
  if (options.aovs && options.aovs->selection.any() &&
      (options.aovs->width != image.width || options.aovs->height != image.height ||
       options.aovs->pixels.size() != image.pixels.size()))
    throw std::invalid_argument("cannot write " + path.string() +
                                ": AOV buffers do not match the image size");
}

}  // namespace

void writeImage(const fs::path& path, const Framebuffer& image, const ImageWriteOptions& options) {
  checkImage(path, image, options);
  writeImage(OutputTarget::prepare(path), image, options);
}

void writeImage(const OutputTarget& target, const Framebuffer& image,
                const ImageWriteOptions& options) {
  checkImage(target.path(), image, options);
  const ImageFormat format = imageFormatFor(target.path());
  target.write([&](int fd) {
    FdSink sink{fd, 0};
    try {
      if (format == ImageFormat::Png)
        writePng(sink, image);
      else
        writeExr(sink, target.path().string(), image, options.exrHalf, options.aovs,
                 options.threads);
    } catch (const std::exception&) {
      if (sink.error != 0) throw std::runtime_error(errnoText(sink.error));
      throw;
    }
    if (sink.error != 0) throw std::runtime_error(errnoText(sink.error));
  });
}

}  // namespace rt
