#include "image_compare.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <new>
#include <stdexcept>
#include <string>
#include <system_error>

#include <ImfChannelList.h>
#include <ImfCompression.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfStdIO.h>
#include <ImfTileDescription.h>
#include <ImfVersion.h>

#include "input_error.h"

namespace rt {

namespace fs = std::filesystem;

namespace {

// Limits on what a header may make the library allocate before a single pixel is decoded: the
// decoded size of one chunk (a block of scanlines or one tile, all channels) and the number of
// chunks (one offset-table entry each). A 32768-wide RGB float image in the largest blocks
// (DWAB, 256 lines) needs 96 MiB.
constexpr uint64_t kMaxChunkBytes = uint64_t(1) << 28;
constexpr uint64_t kMaxChunks = uint64_t(1) << 24;

[[noreturn]] void fail(const fs::path& file, const std::string& reason) {
  throw InputError("cannot read EXR image " + file.string() + ": " + reason);
}

int32_t littleEndian32(const unsigned char b[4]) {
  return int32_t(uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 |
                 uint32_t(b[3]) << 24);
}

// Reads a NUL-terminated attribute name or type of at most maxLength characters.
bool readName(std::ifstream& in, size_t maxLength, std::string& name) {
  name.clear();
  for (;;) {
    const int c = in.get();
    if (c == std::char_traits<char>::eof()) return false;
    if (c == 0) return true;
    if (name.size() == maxLength) return false;
    name.push_back(char(c));
  }
}

// Walks the header's attributes without interpreting them: every declared value size must fit
// in the file, so the library never allocates an attribute larger than the file itself.
void scanHeader(std::ifstream& in, const fs::path& file, uint64_t fileSize, int version) {
  const size_t maxName = (version & Imf::LONG_NAMES_FLAG) ? 255 : 31;
  std::string name, type;
  for (;;) {
    if (!readName(in, maxName, name)) fail(file, "the header is damaged or truncated");
    if (name.empty()) return;  // the end of the header
    unsigned char size[4];
    if (!readName(in, maxName, type) || type.empty() || !in.read(reinterpret_cast<char*>(size), 4))
      fail(file, "the header is damaged or truncated");
    const int32_t n = littleEndian32(size);
    const std::streamoff at = in.tellg();
    if (n < 0 || at < 0 || uint64_t(at) + uint64_t(n) > fileSize)
      fail(file, "the header attribute '" + name + "' is larger than the file");
    in.seekg(n, std::ios::cur);
  }
}

int linesPerChunk(Imf::Compression c) {
  switch (c) {
    case Imf::NO_COMPRESSION:
    case Imf::RLE_COMPRESSION:
    case Imf::ZIPS_COMPRESSION: return 1;
    case Imf::ZIP_COMPRESSION:
    case Imf::PXR24_COMPRESSION: return 16;
    case Imf::PIZ_COMPRESSION:
    case Imf::B44_COMPRESSION:
    case Imf::B44A_COMPRESSION:
    case Imf::DWAA_COMPRESSION: return 32;
    default: return 256;  // DWAB, and the most any compression uses
  }
}

// An upper bound on the tiles of all levels: round-up level sizes, one extra level per axis.
uint64_t tileCountBound(const Imf::TileDescription& t, uint64_t width, uint64_t height) {
  const auto levels = [](uint64_t n) {
    uint64_t count = 1;
    while ((uint64_t(1) << (count - 1)) < n) ++count;
    return count + 1;
  };
  const auto tiles = [](uint64_t n, uint64_t tile) { return (n + tile - 1) / tile; };
  const auto side = [](uint64_t n, uint64_t level) {
    return std::max<uint64_t>(1, (n + (uint64_t(1) << level) - 1) >> level);
  };
  const uint64_t tx = uint64_t(t.xSize), ty = uint64_t(t.ySize);
  uint64_t total = 0;
  switch (t.mode) {
    case Imf::ONE_LEVEL: return tiles(width, tx) * tiles(height, ty);
    case Imf::MIPMAP_LEVELS:
      for (uint64_t l = 0; l < levels(std::max(width, height)); ++l)
        total += tiles(side(width, l), tx) * tiles(side(height, l), ty);
      return total;
    default:  // RIPMAP_LEVELS
      for (uint64_t lx = 0; lx < levels(width); ++lx)
        for (uint64_t ly = 0; ly < levels(height); ++ly)
          total += tiles(side(width, lx), tx) * tiles(side(height, ly), ty);
      return total;
  }
}

// The header's promises, checked before the library or we allocate by them. Runs before the
// library's own sanity check, so it assumes nothing about the values.
void checkHeader(const Imf::Header& header, bool tiled, const fs::path& file) {
  const Imath::Box2i& dw = header.dataWindow();
  const int64_t width = int64_t(dw.max.x) - int64_t(dw.min.x) + 1;
  const int64_t height = int64_t(dw.max.y) - int64_t(dw.min.y) + 1;
  if (width < 1 || height < 1 || width > kMaxExrSide || height > kMaxExrSide)
    fail(file, "the data window is " + std::to_string(width) + "x" + std::to_string(height) +
                   ", outside 1.." + std::to_string(kMaxExrSide) + " on a side");

  uint64_t bytesPerPixel = 0;
  for (auto it = header.channels().begin(); it != header.channels().end(); ++it)
    bytesPerPixel += it.channel().type == Imf::HALF ? 2 : 4;
  for (const char* name : {"R", "G", "B"}) {
    const Imf::Channel* channel = header.channels().findChannel(name);
    if (!channel) fail(file, std::string("it has no ") + name + " channel");
    if (channel->xSampling != 1 || channel->ySampling != 1)
      fail(file, std::string("the ") + name + " channel is subsampled");
  }

  uint64_t chunkPixels = 0, chunks = 0;
  if (tiled) {
    const Imf::TileDescription& t = header.tileDescription();
    if (t.xSize < 1 || t.ySize < 1) fail(file, "the tile size is invalid");
    chunkPixels = uint64_t(t.xSize) * uint64_t(t.ySize);
    chunks = tileCountBound(t, uint64_t(width), uint64_t(height));
  } else {
    const uint64_t lines = uint64_t(linesPerChunk(header.compression()));
    chunkPixels = uint64_t(width) * lines;
    chunks = (uint64_t(height) + lines - 1) / lines;
  }
  if (chunkPixels > kMaxChunkBytes / bytesPerPixel || chunks > kMaxChunks)
    fail(file, "its blocks or tiles are too large or too many");
}

}  // namespace

Framebuffer readExr(const fs::path& file) {
  std::error_code ec;
  const fs::file_status status = fs::status(file, ec);
  if (!fs::exists(status))
    fail(file, ec && ec != std::errc::no_such_file_or_directory ? ec.message() : "no such file");
  if (fs::is_directory(status)) fail(file, "it is a directory");
  const uintmax_t fileSize = fs::file_size(file, ec);
  if (ec) fail(file, ec.message());

  std::ifstream in(file, std::ios::binary);
  if (!in) fail(file, std::error_code(errno, std::generic_category()).message());
  unsigned char start[8];
  if (fileSize < 8 || !in.read(reinterpret_cast<char*>(start), 8) ||
      !Imf::isImfMagic(reinterpret_cast<const char*>(start)))
    fail(file, "not an OpenEXR file");
  const int version = littleEndian32(start + 4);
  if (Imf::getVersion(version) != Imf::EXR_VERSION || !Imf::supportsFlags(Imf::getFlags(version)))
    fail(file, "unsupported OpenEXR version");
  if (Imf::isMultiPart(version) || Imf::isNonImage(version))
    fail(file, "multi-part and deep files are not supported");
  const bool tiled = Imf::isTiled(version);
  scanHeader(in, file, fileSize, version);

  try {
    {
      in.clear();
      in.seekg(8);
      Imf::StdIFStream stream(in, file.c_str());
      Imf::Header header;
      int v = version;
      header.readFrom(stream, v);
      checkHeader(header, tiled, file);  // first: its size checks cannot overflow
      header.sanityCheck(tiled);
    }
    in.clear();
    in.seekg(0);
    Imf::StdIFStream stream(in, file.c_str());
    Imf::InputFile exr(stream);
    if (!exr.isComplete()) fail(file, "the file is truncated or incomplete");

    const Imath::Box2i dw = exr.header().dataWindow();
    Framebuffer image(dw.max.x - dw.min.x + 1, dw.max.y - dw.min.y + 1);
    static_assert(sizeof(Color) == 3 * sizeof(float));
    char* base = reinterpret_cast<char*>(image.pixels.data());
    const size_t xStride = sizeof(Color), yStride = xStride * size_t(image.width);
    Imf::FrameBuffer fb;
    const char* names[3] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c)
      fb.insert(names[c], Imf::Slice::Make(Imf::FLOAT, base + size_t(c) * sizeof(float), dw,
                                           xStride, yStride));
    exr.setFrameBuffer(fb);
    exr.readPixels(dw.min.y, dw.max.y);
    return image;
  } catch (const InputError&) {
    throw;
  } catch (const std::bad_alloc&) {
    fail(file, "out of memory");
  } catch (const std::exception& e) {
    fail(file, e.what());
  }
}

ImageComparison compareImages(const Framebuffer& image, const Framebuffer& reference,
                              double tolerance) {
  const auto consistent = [](const Framebuffer& f) {
    return f.width >= 0 && f.height >= 0 && f.pixels.size() == size_t(f.width) * size_t(f.height);
  };
  if (!consistent(image) || !consistent(reference) || image.width != reference.width ||
      image.height != reference.height)
    throw std::invalid_argument("cannot compare a " + std::to_string(image.width) + "x" +
                                std::to_string(image.height) + " image with a " +
                                std::to_string(reference.width) + "x" +
                                std::to_string(reference.height) + " reference");
  if (!(tolerance >= 0) || !std::isfinite(tolerance))
    throw std::invalid_argument("the comparison tolerance must be a finite number >= 0");

  constexpr double kInf = std::numeric_limits<double>::infinity();
  ImageComparison c;
  double sumSquares = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const Color& a = image.at(x, y);
      const Color& b = reference.at(x, y);
      double largest = 0;
      for (int ch = 0; ch < 3; ++ch) {
        const double u = a[ch], v = b[ch];
        double d = 0;
        if (std::isnan(u) || std::isnan(v))
          d = kInf;
        else if (u != v)
          d = std::abs(u - v);  // exact for floats widened to double; inf against a finite value
        sumSquares += d * d;
        largest = std::max(largest, d);
      }
      if (largest > c.maxAbs) {
        c.maxAbs = largest;
        c.worstX = x;
        c.worstY = y;
      }
      if (largest > tolerance) ++c.pixelsOver;
    }
  const size_t n = image.pixels.size();
  if (n > 0) {
    c.rmse = std::sqrt(sumSquares / (3.0 * double(n)));
    c.fractionOver = double(c.pixelsOver) / double(n);
  }
  return c;
}

namespace {

// The shortest %e form that reads back as the same double: 1e-03, 2.5e-04.
std::string shortest(double v) {
  char buf[64];
  for (int precision = 0; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*e", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

}  // namespace

std::string describe(const ImageComparison& c, const std::string& referenceName, double tolerance) {
  char buf[256];
  std::string line = "compare " + referenceName + ": ";
  std::snprintf(buf, sizeof buf, "RMSE %.1e, max |\u0394| %.1e", c.rmse, c.maxAbs);
  line += buf;
  if (c.worstX >= 0) {
    std::snprintf(buf, sizeof buf, " at (%d, %d)", c.worstX, c.worstY);
    line += buf;
  }
  std::snprintf(buf, sizeof buf, ", %.2f%% of pixels (%zu) over ", 100.0 * c.fractionOver,
                c.pixelsOver);
  return line + buf + shortest(tolerance);
}

}  // namespace rt
