#include "texel_conversion.h"

#include <array>
#include <new>

#include "image_decoder.h"
#include "texel_budget.h"
#include "texture_sampling.h"

namespace rt::image {

namespace {

// OpenImageIO's integer-to-float conversion: the sample times the reciprocal of its maximum,
// both in float (not c / max, which differs by an ulp for 126 of the 256 8-bit values).
constexpr float kInverse255 = 1.0f / 255.0f;
constexpr float kInverse65535 = 1.0f / 65535.0f;

// decodeImage's finishing of a module-decoded value in [0, 1]: srgbToLinear, or the clamp to
// [0, 1] (which changes no such value).
using Table = std::array<float, 256>;

const Table& linearTable() {
  static const Table table = [] {
    Table t{};
    for (int c = 0; c < 256; ++c) t[size_t(c)] = float(c) * kInverse255;
    return t;
  }();
  return table;
}

const Table& srgbTable() {
  static const Table table = [] {
    Table t{};
    for (int c = 0; c < 256; ++c) t[size_t(c)] = srgbToLinear(float(c) * kInverse255);
    return t;
  }();
  return table;
}

uint16_t bigEndian16(const uint8_t* p) { return uint16_t(p[0] << 8 | p[1]); }

}  // namespace

float srgbToLinearTabled(float v) {
  if (v >= 0.0f && v <= 1.0f) {
    const int c = int(v * 255.0f + 0.5f);
    if (float(c) * kInverse255 == v) return srgbTable()[size_t(c)];
  }
  return srgbToLinear(v);
}

SampleConversion::SampleConversion(bool srgb)
    : colour8_(srgb ? srgbTable().data() : linearTable().data()),
      alpha8_(linearTable().data()),
      srgb_(srgb) {}

float SampleConversion::colour16(uint16_t c) const {
  const float v = float(c) * kInverse65535;
  return srgb_ ? srgbToLinear(v) : v;
}

float SampleConversion::alpha16(uint16_t c) const { return float(c) * kInverse65535; }

void SampleConversion::row8(const uint8_t* s, int width, int channels, glm::vec4* texels) const {
  glm::vec4* const end = texels + width;
  switch (channels) {
    case 1:
      for (glm::vec4* t = texels; t != end; ++t, s += 1)
        *t = glm::vec4(glm::vec3(colour8_[s[0]]), 1.0f);
      break;
    case 2:
      for (glm::vec4* t = texels; t != end; ++t, s += 2)
        *t = glm::vec4(glm::vec3(colour8_[s[0]]), alpha8_[s[1]]);
      break;
    case 3:
      for (glm::vec4* t = texels; t != end; ++t, s += 3)
        *t = glm::vec4(colour8_[s[0]], colour8_[s[1]], colour8_[s[2]], 1.0f);
      break;
    default:
      for (glm::vec4* t = texels; t != end; ++t, s += 4)
        *t = glm::vec4(colour8_[s[0]], colour8_[s[1]], colour8_[s[2]], alpha8_[s[3]]);
      break;
  }
}

void SampleConversion::row16(const uint8_t* s, int width, int channels, glm::vec4* texels) const {
  for (glm::vec4* t = texels; t != texels + width; ++t, s += 2 * channels) {
    const bool gray = channels < 3;
    const float r = colour16(bigEndian16(s));
    *t = glm::vec4(r, gray ? r : colour16(bigEndian16(s + 2)),
                   gray ? r : colour16(bigEndian16(s + 4)),
                   channels == 2   ? alpha16(bigEndian16(s + 2))
                   : channels == 4 ? alpha16(bigEndian16(s + 6))
                                   : 1.0f);
  }
}

std::optional<TextureImage> allocateImage(const char* format, long width, long height,
                                          std::string& error) {
  constexpr long kMax = kMaxImageDimension;
  if (width <= 0 || height <= 0) {
    error = std::string(format) + ": the header describes an empty image";
    return std::nullopt;
  }
  if (width > kMax || height > kMax) {
    error = std::string(format) + ": the image is " + std::to_string(width) + " x " +
            std::to_string(height) + " pixels; the largest accepted is " + std::to_string(kMax) +
            " x " + std::to_string(kMax);
    return std::nullopt;
  }
  if (!chargeTexels(format, width, height, error)) return std::nullopt;
  TextureImage image;
  try {
    image.texels.resize(size_t(width) * size_t(height));
  } catch (const std::bad_alloc&) {
    error = std::string(format) + ": no memory for " + std::to_string(width) + " x " +
            std::to_string(height) + " texels";
    return std::nullopt;
  }
  image.width = int(width);
  image.height = int(height);
  return image;
}

}  // namespace rt::image
