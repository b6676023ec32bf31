// sRGB decoding through the 8-bit table: the same floats as the formula, on every 8-bit value and
// through both paths (the own decoders' rows and the module's finishing).
#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "texel_conversion.h"
#include "texture_sampling.h"

namespace {

// IEC 61966-2-1's inverse transfer function in double: the independent closed form.
double srgbClosedForm(double c) {
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

TEST(SrgbTable, EveryEightBitValueIsTheFormulasFloat) {
  std::vector<uint8_t> samples(256);
  for (int c = 0; c < 256; ++c) samples[size_t(c)] = uint8_t(c);
  std::vector<glm::vec4> texels(256);
  rt::image::SampleConversion(true).row8(samples.data(), 256, 1, texels.data());
  for (int c = 0; c < 256; ++c) {
    const float v = float(c) * (1.0f / 255.0f);
    EXPECT_EQ(texels[size_t(c)].r, rt::srgbToLinear(v)) << c;
    EXPECT_EQ(rt::image::srgbToLinearTabled(v), rt::srgbToLinear(v)) << c;
    // the formula's float is the closed form's double rounded (to within half an ulp of float)
    EXPECT_NEAR(texels[size_t(c)].r, srgbClosedForm(double(v)),
                std::ldexp(1.0, -24) * std::max(1e-30, srgbClosedForm(double(v))) + 1e-12)
        << c;
  }
}

TEST(SrgbTable, ValuesBetweenEightBitSamplesUseTheFormula) {
  for (int k = 0; k <= 4096; ++k) {
    const float v = float(k) / 4096.0f + 1e-5f;
    EXPECT_EQ(rt::image::srgbToLinearTabled(v), rt::srgbToLinear(v)) << v;
  }
  EXPECT_EQ(rt::image::srgbToLinearTabled(-0.5f), 0.0f);
  EXPECT_EQ(rt::image::srgbToLinearTabled(2.0f), 1.0f);
  EXPECT_EQ(rt::image::srgbToLinearTabled(std::nanf("")), 0.0f);
}

}  // namespace
