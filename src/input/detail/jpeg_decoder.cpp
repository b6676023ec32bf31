#include "jpeg_decoder.h"

// jpeglib.h needs size_t and FILE declared before it.
#include <cstddef>
#include <cstdio>

#include <jerror.h>
#include <jpeglib.h>

#include <algorithm>
#include <csetjmp>
#include <cstdint>
#include <vector>

#include "texel_conversion.h"

namespace rt::image {

namespace {

// libjpeg's error manager with the place to jump back to and the message.
struct ErrorManager {
  jpeg_error_mgr pub;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
};

// One decode's libjpeg state. libjpeg reports errors by longjmp to the setjmp in readHeader or
// readPixels, so everything with a destructor lives here, outside those frames.
struct JpegReader {
  jpeg_decompress_struct cinfo{};
  ErrorManager errors{};
  bool created = false;
  std::vector<uint8_t> samples;  // one row of output samples

  ~JpegReader() {
    if (created) jpeg_destroy_decompress(&cinfo);
  }
};

[[noreturn]] void onError(j_common_ptr cinfo) {
  auto& errors = *reinterpret_cast<ErrorManager*>(cinfo->err);
  cinfo->err->format_message(cinfo, errors.message);
  std::longjmp(errors.jump, 1);
}

// Warnings (msg_level −1) are not reported, as OpenImageIO does not fail on them, except the
// one that means the data ends early: libjpeg would fill the rest of the image with gray.
void onMessage(j_common_ptr cinfo, int level) {
  if (level == -1 && cinfo->err->msg_code == JWRN_JPEG_EOF) onError(cinfo);
}

// The header read and the output colour space chosen: libjpeg's default (gray stays gray,
// YCbCr and RGB become RGB) but CMYK for CMYK and YCCK, which OpenImageIO converts to RGB itself.
// Returns false (with the message) on a libjpeg error.
bool readHeader(JpegReader& reader, std::span<const unsigned char> bytes) {
  jpeg_decompress_struct& cinfo = reader.cinfo;
  cinfo.err = jpeg_std_error(&reader.errors.pub);
  reader.errors.pub.error_exit = onError;
  reader.errors.pub.emit_message = onMessage;
  // Nothing to stderr: libjpeg's own printing of a message; rt says what failed in one line.
  reader.errors.pub.output_message = [](j_common_ptr) {};
  if (setjmp(reader.errors.jump)) return false;
  jpeg_create_decompress(&cinfo);
  reader.created = true;
  jpeg_mem_src(&cinfo, bytes.data(), static_cast<unsigned long>(bytes.size()));
  jpeg_read_header(&cinfo, TRUE);
  if (cinfo.jpeg_color_space == JCS_CMYK || cinfo.jpeg_color_space == JCS_YCCK)
    cinfo.out_color_space = JCS_CMYK;
  return true;
}

// OpenImageIO's CMYK to RGB, for JPEGs storing inverted CMYK (Adobe's convention): R = C · K and
// so on in float, each rounded back to 8 bits.
void cmykToRgb(uint8_t* samples, int width) {
  constexpr float k = 1.0f / 255.0f;
  const auto to8 = [](float v) { return uint8_t(std::clamp(v * 255.0f + 0.5f, 0.0f, 255.0f)); };
  for (int x = 0; x < width; ++x) {
    const uint8_t* in = samples + 4 * x;
    const float black = float(in[3]) * k;
    const float c = float(in[0]) * k, m = float(in[1]) * k, y = float(in[2]) * k;
    uint8_t* out = samples + 3 * x;  // behind in: each pixel is read before it is overwritten
    out[0] = to8(c * black);
    out[1] = to8(m * black);
    out[2] = to8(y * black);
  }
}

// Decompression started and every scanline read into image's texels. Returns false (with the
// message) on a libjpeg error.
bool readPixels(JpegReader& reader, const SampleConversion& convert, TextureImage& image) {
  jpeg_decompress_struct& cinfo = reader.cinfo;
  if (setjmp(reader.errors.jump)) return false;
  jpeg_start_decompress(&cinfo);
  const bool cmyk = cinfo.out_color_space == JCS_CMYK;
  const int channels = cmyk ? 3 : cinfo.output_components;
  while (cinfo.output_scanline < cinfo.output_height) {
    const size_t y = cinfo.output_scanline;
    JSAMPROW row = reader.samples.data();
    if (jpeg_read_scanlines(&cinfo, &row, 1) != 1) return false;
    if (cmyk) cmykToRgb(row, image.width);
    convert.row8(row, image.width, channels, image.texels.data() + y * size_t(image.width));
  }
  // Like OpenImageIO, the decoder stops at the last scanline; what follows it is not read.
  return true;
}

}  // namespace

bool hasJpegSignature(std::span<const unsigned char> bytes) {
  return bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF;
}

std::optional<TextureImage> decodeJpeg(std::span<const unsigned char> bytes, bool srgb,
                                       std::string& error) {
  JpegReader reader;
  const auto failed = [&] {
    error = std::string("jpeg: ") +
            (reader.errors.message[0] ? reader.errors.message : "libjpeg error");
    return std::nullopt;
  };
  if (!readHeader(reader, bytes)) return failed();
  jpeg_decompress_struct& cinfo = reader.cinfo;
  const bool gray = cinfo.jpeg_color_space == JCS_GRAYSCALE && cinfo.num_components == 1;
  const bool rgb = (cinfo.jpeg_color_space == JCS_YCbCr || cinfo.jpeg_color_space == JCS_RGB) &&
                   cinfo.num_components == 3;
  const bool cmyk = cinfo.out_color_space == JCS_CMYK && cinfo.num_components == 4;
  if (!gray && !rgb && !cmyk) {
    error = "jpeg: " + std::to_string(cinfo.num_components) +
            " components in a colour space other than gray, YCbCr, RGB, CMYK or YCCK are not "
            "supported";
    return std::nullopt;
  }
  // The size from the frame header, before libjpeg allocates anything for the image.
  std::optional<TextureImage> image =
      allocateImage("jpeg", long(cinfo.image_width), long(cinfo.image_height), error);
  if (!image) return std::nullopt;
  try {
    reader.samples.resize(size_t(image->width) * size_t(cmyk ? 4 : cinfo.num_components));
  } catch (const std::bad_alloc&) {
    error = "jpeg: no memory for a row of " + std::to_string(image->width) + " pixels";
    return std::nullopt;
  }
  if (!readPixels(reader, SampleConversion(srgb), *image)) return failed();
  return image;
}

}  // namespace rt::image
