#include "texture_sampling.h"

#include <cmath>

#include <glm/vec3.hpp>

namespace rt {

int wrapTexel(int i, int n, Wrap mode) {
  switch (mode) {
    case Wrap::ClampToEdge: return i < 0 ? 0 : i >= n ? n - 1 : i;
    case Wrap::MirroredRepeat: {
      const int period = 2 * n;
      int k = i % period;
      if (k < 0) k += period;
      return k < n ? k : period - 1 - k;
    }
    default: {
      int k = i % n;
      return k < 0 ? k + n : k;
    }
  }
}

glm::vec2 transformUv(const TextureRef& ref, glm::vec2 uv) {
  const glm::vec3 p = ref.uvTransform * glm::vec3(uv, 1.0f);
  return {p.x, p.y};
}

glm::vec4 sampleTexture(const TextureImage& image, const TextureRef& ref, glm::vec2 uv) {
  if (image.width <= 0 || image.height <= 0) return glm::vec4(1.0f);
  const glm::vec2 st = transformUv(ref, uv);
  // Non-finite coordinates (from a hostile transform) read texel 0 rather than index with them.
  const double x = std::isfinite(st.x) ? double(st.x) * image.width - 0.5 : 0.0;
  const double y = std::isfinite(st.y) ? double(st.y) * image.height - 0.5 : 0.0;
  const double fx = std::floor(x), fy = std::floor(y);
  // Far-away coordinates are brought within a period first, so that the int conversion is exact.
  auto reduce = [](double f, int n, Wrap mode) {
    if (mode == Wrap::ClampToEdge) return f < -1.0 ? -1.0 : f > n ? double(n) : f;
    const double period = mode == Wrap::MirroredRepeat ? 2.0 * n : double(n);
    return f - period * std::floor(f / period);
  };
  const int x0 = int(reduce(fx, image.width, ref.wrapS)),
            y0 = int(reduce(fy, image.height, ref.wrapT));
  const float ax = float(x - fx), ay = float(y - fy);
  const int xa = wrapTexel(x0, image.width, ref.wrapS),
            xb = wrapTexel(x0 + 1, image.width, ref.wrapS);
  const int ya = wrapTexel(y0, image.height, ref.wrapT),
            yb = wrapTexel(y0 + 1, image.height, ref.wrapT);
  auto at = [&](int tx, int ty) {
    return image.texels[size_t(ty) * size_t(image.width) + size_t(tx)];
  };
  const glm::vec4 top = at(xa, ya) * (1.0f - ax) + at(xb, ya) * ax;
  const glm::vec4 bottom = at(xa, yb) * (1.0f - ax) + at(xb, yb) * ax;
  return top * (1.0f - ay) + bottom * ay;
}

float srgbToLinear(float c) {
  if (!(c > 0.0f)) return 0.0f;
  if (c >= 1.0f) return 1.0f;
  return c <= 0.04045f ? c / 12.92f : float(std::pow((double(c) + 0.055) / 1.055, 2.4));
}

}  // namespace rt
