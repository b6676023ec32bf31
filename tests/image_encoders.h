// PNG and JPEG files made in memory with libpng and libjpeg, for the decoder tests: every PNG
// colour type and bit depth, palettes, tRNS, Adam7, extra chunks; JPEGs in every colour space
// libjpeg writes, baseline or progressive, with chosen subsampling.
#pragma once

#include <jpeglib.h>
#include <png.h>

#include <csetjmp>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace rt::test {

using Bytes = std::vector<unsigned char>;

struct PngSpec {
  int width = 1;
  int height = 1;
  int colorType = PNG_COLOR_TYPE_RGB;
  int bitDepth = 8;
  bool interlaced = false;
  std::vector<png_color> palette;              // PNG_COLOR_TYPE_PALETTE
  std::vector<uint8_t> paletteAlpha;           // tRNS of a palette image
  std::optional<png_color_16> transparent;     // tRNS of a gray or RGB image
  std::optional<double> gamma;                 // gAMA
  bool srgbChunk = false;                      // sRGB
  std::optional<png_color_8> significantBits;  // sBIT
};

inline void appendToBytes(png_structp png, png_bytep data, png_size_t size) {
  auto* out = static_cast<Bytes*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + size);
}

// The samples per pixel of a PNG colour type.
inline int pngChannels(int colorType) {
  switch (colorType) {
    case PNG_COLOR_TYPE_GRAY: return 1;
    case PNG_COLOR_TYPE_GRAY_ALPHA: return 2;
    case PNG_COLOR_TYPE_RGB: return 3;
    case PNG_COLOR_TYPE_RGB_ALPHA: return 4;
    default: return 1;  // palette indices
  }
}

inline size_t pngRowBytes(const PngSpec& spec) {
  return (size_t(spec.width) * size_t(pngChannels(spec.colorType)) * size_t(spec.bitDepth) + 7) / 8;
}

// A PNG of `rows`: height rows of pngRowBytes(spec) bytes each, packed as PNG stores them
// (samples below 8 bits packed from the high bit, 16-bit samples big-endian). Empty on failure.
inline Bytes encodePng(const PngSpec& spec, const Bytes& rows) {
  std::vector<png_bytep> pointers(static_cast<size_t>(spec.height));
  const size_t rowBytes = pngRowBytes(spec);
  for (int y = 0; y < spec.height; ++y)
    pointers[size_t(y)] = const_cast<png_bytep>(rows.data()) + size_t(y) * rowBytes;
  Bytes out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    out.clear();
    return out;
  }
  png_set_write_fn(png, &out, appendToBytes, nullptr);
  png_set_IHDR(png, info, png_uint_32(spec.width), png_uint_32(spec.height), spec.bitDepth,
               spec.colorType, spec.interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  if (!spec.palette.empty()) png_set_PLTE(png, info, spec.palette.data(), int(spec.palette.size()));
  if (!spec.paletteAlpha.empty())
    png_set_tRNS(png, info, spec.paletteAlpha.data(), int(spec.paletteAlpha.size()), nullptr);
  if (spec.transparent) {
    png_color_16 t = *spec.transparent;
    png_set_tRNS(png, info, nullptr, 0, &t);
  }
  if (spec.gamma) png_set_gAMA(png, info, *spec.gamma);
  if (spec.srgbChunk) png_set_sRGB(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  if (spec.significantBits) {
    png_color_8 bits = *spec.significantBits;
    png_set_sBIT(png, info, &bits);
  }
  png_set_rows(png, info, pointers.data());
  png_write_png(png, info, PNG_TRANSFORM_IDENTITY, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

inline uint32_t crc32(const unsigned char* data, size_t size) {
  uint32_t crc = 0xffffffffu;
  for (size_t i = 0; i < size; ++i) {
    crc ^= data[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

inline void appendBigEndian(Bytes& out, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(uint8_t(v >> shift));
}

// A PNG chunk: length, type, data and the CRC over type and data.
inline Bytes pngChunk(const char* type, const Bytes& data) {
  Bytes out;
  appendBigEndian(out, uint32_t(data.size()));
  Bytes typed(type, type + 4);
  typed.insert(typed.end(), data.begin(), data.end());
  out.insert(out.end(), typed.begin(), typed.end());
  appendBigEndian(out, crc32(typed.data(), typed.size()));
  return out;
}

// The PNG with a chunk inserted right after IHDR (signature 8 bytes, IHDR 25).
inline Bytes withChunkAfterHeader(const Bytes& png, const Bytes& chunk) {
  Bytes out(png.begin(), png.begin() + 33);
  out.insert(out.end(), chunk.begin(), chunk.end());
  out.insert(out.end(), png.begin() + 33, png.end());
  return out;
}

struct JpegSpec {
  int width = 1;
  int height = 1;
  J_COLOR_SPACE input = JCS_RGB;        // JCS_GRAYSCALE, JCS_RGB or JCS_CMYK samples
  std::optional<J_COLOR_SPACE> stored;  // the file's colour space, if not libjpeg's default
  int quality = 90;
  bool progressive = false;
  bool optimize = false;
  bool arithmetic = false;
  int restartRows = 0;
  // Sampling factors of the first component (the others are 1 × 1): 2 × 2 is 4:2:0.
  int hSampling = 2;
  int vSampling = 2;
};

struct JpegErrors {
  jpeg_error_mgr pub;
  std::jmp_buf jump;
};

inline int jpegChannels(J_COLOR_SPACE space) {
  return space == JCS_GRAYSCALE ? 1 : space == JCS_CMYK ? 4 : 3;
}

// A JPEG of width × height pixels of jpegChannels(spec.input) interleaved 8-bit samples, rows
// from the top. Empty on failure (an option this libjpeg does not support).
inline Bytes encodeJpeg(const JpegSpec& spec, const Bytes& samples) {
  jpeg_compress_struct cinfo{};
  JpegErrors errors{};
  cinfo.err = jpeg_std_error(&errors.pub);
  errors.pub.error_exit = [](j_common_ptr c) {
    std::longjmp(reinterpret_cast<JpegErrors*>(c->err)->jump, 1);
  };
  errors.pub.output_message = [](j_common_ptr) {};
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  if (setjmp(errors.jump)) {
    jpeg_destroy_compress(&cinfo);
    free(buffer);
    return {};
  }
  jpeg_create_compress(&cinfo);
  jpeg_mem_dest(&cinfo, &buffer, &size);
  cinfo.image_width = JDIMENSION(spec.width);
  cinfo.image_height = JDIMENSION(spec.height);
  cinfo.input_components = jpegChannels(spec.input);
  cinfo.in_color_space = spec.input;
  jpeg_set_defaults(&cinfo);
  if (spec.stored) jpeg_set_colorspace(&cinfo, *spec.stored);
  jpeg_set_quality(&cinfo, spec.quality, TRUE);
  if (cinfo.num_components > 1) {
    cinfo.comp_info[0].h_samp_factor = spec.hSampling;
    cinfo.comp_info[0].v_samp_factor = spec.vSampling;
    for (int c = 1; c < cinfo.num_components; ++c)
      cinfo.comp_info[c].h_samp_factor = cinfo.comp_info[c].v_samp_factor = 1;
    if (cinfo.jpeg_color_space == JCS_YCCK)  // K at full resolution, like Y
      cinfo.comp_info[3].h_samp_factor = spec.hSampling,
      cinfo.comp_info[3].v_samp_factor = spec.vSampling;
  }
  cinfo.optimize_coding = spec.optimize ? TRUE : FALSE;
  cinfo.arith_code = spec.arithmetic ? TRUE : FALSE;
  cinfo.restart_in_rows = spec.restartRows;
  if (spec.progressive) jpeg_simple_progression(&cinfo);
  jpeg_start_compress(&cinfo, TRUE);
  const size_t rowBytes = size_t(spec.width) * size_t(cinfo.input_components);
  while (cinfo.next_scanline < cinfo.image_height) {
    JSAMPROW row = const_cast<JSAMPROW>(samples.data()) + cinfo.next_scanline * rowBytes;
    jpeg_write_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_compress(&cinfo);
  jpeg_destroy_compress(&cinfo);
  Bytes out(buffer, buffer + size);
  free(buffer);
  return out;
}

}  // namespace rt::test
