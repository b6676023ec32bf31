#include "png_decoder.h"

#include <png.h>

#include <csetjmp>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "image_decoder.h"
#include "texel_conversion.h"

namespace rt::image {

namespace {

// One decode's libpng state and what it reads. libpng reports errors by longjmp to the
// setjmp in readPixels, so everything with a destructor lives here, outside that frame.
struct PngReader {
  std::span<const unsigned char> bytes;
  size_t offset = 0;
  png_structp png = nullptr;
  png_infop info = nullptr;
  size_t fileRowBytes = 0;  // a row's bytes as the file stores it, before any expansion
  png_uint_32 fileHeight = 0;
  char message[256] = "";        // libpng's error, or ours from the read callback
  std::vector<uint8_t> samples;  // one row, or the whole image when interlaced
  std::vector<png_bytep> rows;   // into samples, when interlaced

  ~PngReader() { png_destroy_read_struct(&png, &info, nullptr); }
};

void onError(png_structp png, png_const_charp message) {
  auto& reader = *static_cast<PngReader*>(png_get_error_ptr(png));
  if (reader.message[0] == '\0')  // the read callback's reason comes first
    std::snprintf(reader.message, sizeof reader.message, "%s", message);
  png_longjmp(png, 1);
}

void onWarning(png_structp, png_const_charp) {}  // as OpenImageIO: warnings are not reported

void readBytes(png_structp png, png_bytep data, size_t length) {
  auto& reader = *static_cast<PngReader*>(png_get_io_ptr(png));
  if (length > reader.bytes.size() - reader.offset) {
    std::snprintf(reader.message, sizeof reader.message,
                  "the data ends early (truncated after %zu bytes)", reader.bytes.size());
    png_error(png, reader.message);
  }
  std::memcpy(data, reader.bytes.data() + reader.offset, length);
  reader.offset += length;
}

// The header read and the transformations set, as OpenImageIO's PNG reader sets them: palette
// to RGB, gray below 8 bits to 8, tRNS to an alpha channel; 16 bits stay 16. No gamma and no
// alpha mode: the samples are the file's. Returns false (with reader.message) on a libpng error.
bool readHeader(PngReader& reader) {
  if (setjmp(png_jmpbuf(reader.png))) return false;
  png_set_read_fn(reader.png, &reader, readBytes);
  png_read_info(reader.png, reader.info);
  reader.fileRowBytes = png_get_rowbytes(reader.png, reader.info);
  reader.fileHeight = png_get_image_height(reader.png, reader.info);
  png_set_expand(reader.png);
  png_set_interlace_handling(reader.png);
  png_read_update_info(reader.png, reader.info);
  return true;
}

// Every row into image's texels. Returns false (with reader.message) on a libpng error.
bool readPixels(PngReader& reader, const SampleConversion& convert, TextureImage& image) {
  if (setjmp(png_jmpbuf(reader.png))) return false;
  png_structp png = reader.png;
  const int channels = png_get_channels(png, reader.info);
  const bool sixteen = png_get_bit_depth(png, reader.info) == 16;
  const size_t rowBytes = png_get_rowbytes(png, reader.info);
  const auto toTexels = [&](const uint8_t* row, int y) {
    glm::vec4* texels = image.texels.data() + size_t(y) * size_t(image.width);
    if (sixteen)
      convert.row16(row, image.width, channels, texels);
    else
      convert.row8(row, image.width, channels, texels);
  };
  if (png_get_interlace_type(png, reader.info) == PNG_INTERLACE_NONE) {
    for (int y = 0; y < image.height; ++y) {
      png_read_row(png, reader.samples.data(), nullptr);
      toTexels(reader.samples.data(), y);
    }
  } else {  // each pass refines every row: the whole image is read first
    for (int y = 0; y < image.height; ++y) reader.rows[size_t(y)] = &reader.samples[y * rowBytes];
    png_read_image(png, reader.rows.data());
    for (int y = 0; y < image.height; ++y) toTexels(reader.rows[size_t(y)], y);
  }
  // The last row read, libpng has checked the image data's end and its CRC; what follows
  // (ancillary chunks, IEND) is not read, as OpenImageIO does not read it.
  return true;
}

// Whether the file is large enough for the image its header describes. Deflate expands at most
// 1032-fold (258-byte matches in 2 bits), so a file needs at least 1/1032 of the filtered rows'
// bytes: a small file claiming a large image is refused before anything is allocated for it.
bool holdsItsImage(const PngReader& reader) {
  const double filtered = double(reader.fileRowBytes + 1) * double(reader.fileHeight);
  return filtered <= 1032.0 * double(reader.bytes.size()) + 1024.0;
}

}  // namespace

bool hasPngSignature(std::span<const unsigned char> bytes) {
  return bytes.size() >= 8 && png_sig_cmp(bytes.data(), 0, 8) == 0;
}

std::optional<TextureImage> decodePng(std::span<const unsigned char> bytes, bool srgb,
                                      std::string& error) {
  PngReader reader;
  reader.bytes = bytes;
  reader.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &reader, onError, onWarning);
  if (reader.png) reader.info = png_create_info_struct(reader.png);
  if (!reader.png || !reader.info) {
    error = "png: cannot create libpng's read structures";
    return std::nullopt;
  }
  const auto failed = [&] {
    error = std::string("png: ") + (reader.message[0] ? reader.message : "libpng error");
    return std::nullopt;
  };
  if (!readHeader(reader)) return failed();
  const long width = long(png_get_image_width(reader.png, reader.info));
  const long height = long(png_get_image_height(reader.png, reader.info));
  if (width <= kMaxImageDimension && height <= kMaxImageDimension && !holdsItsImage(reader)) {
    error = "png: " + std::to_string(bytes.size()) + " bytes cannot hold the " +
            std::to_string(width) + " x " + std::to_string(height) +
            " image the header describes (truncated data)";
    return std::nullopt;
  }
  std::optional<TextureImage> image = allocateImage("png", width, height, error);
  if (!image) return std::nullopt;
  const size_t rowBytes = png_get_rowbytes(reader.png, reader.info);
  const bool interlaced = png_get_interlace_type(reader.png, reader.info) != PNG_INTERLACE_NONE;
  try {
    reader.samples.resize(rowBytes * (interlaced ? size_t(image->height) : 1));
    if (interlaced) reader.rows.resize(size_t(image->height));
  } catch (const std::bad_alloc&) {
    error = "png: no memory for the samples of " + std::to_string(image->width) + " x " +
            std::to_string(image->height) + " pixels";
    return std::nullopt;
  }
  if (!readPixels(reader, SampleConversion(srgb), *image)) return failed();
  return image;
}

}  // namespace rt::image
