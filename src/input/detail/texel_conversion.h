// How the input stage's own PNG and JPEG decoders turn integer samples into texels, so that they
// give the floats the OpenImageIO module path gives: c · (1/255) or c · (1/65535) computed in float
// (OpenImageIO's conversion), then what decodeImage does to every decoded image (colour channels
// from sRGB to linear when asked, alpha linear).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include <glm/vec4.hpp>

#include "texture.h"

namespace rt::image {

// Where samples of one image go: the conversion of 8- and 16-bit samples for its colour channels
// (sRGB-decoded or not) and for its alpha channel.
class SampleConversion {
 public:
  explicit SampleConversion(bool srgb);

  // Samples in the layout a decoder hands over: `channels` interleaved samples per pixel (1 gray,
  // 2 gray and alpha, 3 RGB, 4 RGBA), 8-bit, or 16-bit big-endian (PNG's order); gray expands
  // to R = G = B and a missing alpha reads as 1.
  void row8(const uint8_t* samples, int width, int channels, glm::vec4* texels) const;
  void row16(const uint8_t* samples, int width, int channels, glm::vec4* texels) const;

 private:
  float colour16(uint16_t c) const;
  float alpha16(uint16_t c) const;

  const float* colour8_;  // 256 entries
  const float* alpha8_;   // 256 entries
  bool srgb_;
};

// srgbToLinear(v) through the 8-bit table when v is an 8-bit sample's float (c · (1/255), as
// every decoder here and OpenImageIO give them), else through the formula: the same value either
// way, without a pow per channel for most texels.
float srgbToLinearTabled(float v);

// A width × height image with its texels allocated, or nullopt and error set: a size outside
// 1 … kMaxImageDimension (said as OpenImageIO's module says it), or no memory. `format` opens
// the message ("png", "jpeg").
std::optional<TextureImage> allocateImage(const char* format, long width, long height,
                                          std::string& error);

}  // namespace rt::image
