#include "texture_sampling.h"

#include "mip_pyramid.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>
#include <glm/mat2x2.hpp>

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

namespace {

// A texture coordinate in texels of a row of n (texel centres at i + 0.5), non-finite read as 0.
double texelCoordinate(float st, int n) { return std::isfinite(st) ? double(st) * n - 0.5 : 0.0; }

// Far-away coordinates are brought within a period first, so that the int conversion is exact.
double reducePeriod(double f, int n, Wrap mode) {
  if (mode == Wrap::ClampToEdge) return f < -1.0 ? -1.0 : f > n ? double(n) : f;
  const double period = mode == Wrap::MirroredRepeat ? 2.0 * n : double(n);
  return f - period * std::floor(f / period);
}

glm::vec4 bilinear(const LevelView& level, const TextureRef& ref, glm::vec2 st) {
  const double x = texelCoordinate(st.x, level.width);
  const double y = texelCoordinate(st.y, level.height);
  const double fx = std::floor(x), fy = std::floor(y);
  const int x0 = int(reducePeriod(fx, level.width, ref.wrapS)),
            y0 = int(reducePeriod(fy, level.height, ref.wrapT));
  const float ax = float(x - fx), ay = float(y - fy);
  const int xa = wrapTexel(x0, level.width, ref.wrapS),
            xb = wrapTexel(x0 + 1, level.width, ref.wrapS);
  const int ya = wrapTexel(y0, level.height, ref.wrapT),
            yb = wrapTexel(y0 + 1, level.height, ref.wrapT);
  auto at = [&](int tx, int ty) {
    return level.texels[size_t(ty) * size_t(level.width) + size_t(tx)];
  };
  const glm::vec4 top = at(xa, ya) * (1.0f - ax) + at(xb, ya) * ax;
  const glm::vec4 bottom = at(xa, yb) * (1.0f - ax) + at(xb, yb) * ax;
  return top * (1.0f - ay) + bottom * ay;
}

// The texel whose square holds st (NEAREST): texel i covers [i, i + 1) / n.
glm::vec4 nearest(const LevelView& level, const TextureRef& ref, glm::vec2 st) {
  const double x = std::floor(texelCoordinate(st.x, level.width) + 0.5);
  const double y = std::floor(texelCoordinate(st.y, level.height) + 0.5);
  const int tx = wrapTexel(int(reducePeriod(x, level.width, ref.wrapS)), level.width, ref.wrapS);
  const int ty = wrapTexel(int(reducePeriod(y, level.height, ref.wrapT)), level.height, ref.wrapT);
  return level.texels[size_t(ty) * size_t(level.width) + size_t(tx)];
}

glm::vec4 filtered(const LevelView& level, const TextureRef& ref, glm::vec2 st, TexelFilter f) {
  return f == TexelFilter::Nearest ? nearest(level, ref, st) : bilinear(level, ref, st);
}

}  // namespace

glm::vec4 sampleTexture(const TextureImage& image, const TextureRef& ref, glm::vec2 uv) {
  if (image.width <= 0 || image.height <= 0) return glm::vec4(1.0f);
  return bilinear(mipLevel(image, 0), ref, transformUv(ref, uv));
}

float mipLevelOf(const TextureImage& image, const TextureRef& ref, const UvFootprint& footprint) {
  const glm::mat2 linear(glm::vec2(ref.uvTransform[0]), glm::vec2(ref.uvTransform[1]));
  const glm::vec2 size(float(image.width), float(image.height));
  const glm::vec2 dx = linear * footprint.dx * size, dy = linear * footprint.dy * size;
  const float rho2 = std::max(glm::dot(dx, dx), glm::dot(dy, dy));
  if (std::isnan(rho2)) return 0.0f;
  return rho2 > 0.0f ? 0.5f * std::log2(rho2) : -std::numeric_limits<float>::infinity();
}

glm::vec4 sampleTexture(const TextureImage& image, const TextureRef& ref, glm::vec2 uv,
                        const UvFootprint& footprint, bool mipmapAlways) {
  if (image.width <= 0 || image.height <= 0) return glm::vec4(1.0f);
  const glm::vec2 st = transformUv(ref, uv);
  const float lambda = mipLevelOf(image, ref, footprint);
  const MipFilter mip =
      mipmapAlways && ref.mipFilter == MipFilter::None ? MipFilter::Linear : ref.mipFilter;
  if (!(lambda > 0.0f)) return filtered(mipLevel(image, 0), ref, st, ref.magFilter);
  if (mip == MipFilter::None) return filtered(mipLevel(image, 0), ref, st, ref.minFilter);
  const float top = float(image.levelCount() - 1);
  if (mip == MipFilter::Nearest) {
    const int level = int(std::min(std::floor(lambda + 0.5f), top));
    return filtered(mipLevel(image, level), ref, st, ref.minFilter);
  }
  if (!(lambda < top)) return filtered(mipLevel(image, int(top)), ref, st, ref.minFilter);
  const float base = std::floor(lambda), blend = lambda - base;
  const glm::vec4 a = filtered(mipLevel(image, int(base)), ref, st, ref.minFilter);
  const glm::vec4 b = filtered(mipLevel(image, int(base) + 1), ref, st, ref.minFilter);
  return a * (1.0f - blend) + b * blend;
}

float srgbToLinear(float c) {
  if (!(c > 0.0f)) return 0.0f;
  if (c >= 1.0f) return 1.0f;
  return c <= 0.04045f ? c / 12.92f : float(std::pow((double(c) + 0.055) / 1.055, 2.4));
}

}  // namespace rt
