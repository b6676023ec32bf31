// Comparing the bench programs' renders: bit-identical images, and an image's error against a
// reference.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstring>

#include "framebuffer.h"
#include "image_output.h"

namespace bench {

inline bool samePixels(const rt::Framebuffer& a, const rt::Framebuffer& b) {
  return a.pixels.size() == b.pixels.size() &&
         std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(rt::Color)) == 0;
}

struct ImageError {
  // of the 8-bit sRGB display values scaled to [0, 1]: what a viewer sees
  double rmseDisplay = 0.0;
  double rmseLinear = 0.0;  // of the unclamped linear values
  double maxAbsLinear = 0.0;
};

// Root mean square and largest differences over all pixels and channels of `a` against `ref`.
inline ImageError imageError(const rt::Framebuffer& a, const rt::Framebuffer& ref) {
  double sumDisplay = 0.0, sumLinear = 0.0, maxAbs = 0.0;
  for (size_t i = 0; i < ref.pixels.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const double dd =
          (double(rt::encodeSrgb8(a.pixels[i][c])) - double(rt::encodeSrgb8(ref.pixels[i][c]))) /
          255.0;
      const double dl = double(a.pixels[i][c]) - double(ref.pixels[i][c]);
      sumDisplay += dd * dd;
      sumLinear += dl * dl;
      maxAbs = std::max(maxAbs, std::abs(dl));
    }
  }
  const double n = 3.0 * double(ref.pixels.size());
  return {std::sqrt(sumDisplay / n), std::sqrt(sumLinear / n), maxAbs};
}

}  // namespace bench
