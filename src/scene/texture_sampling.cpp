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

// wrapTexel for i within a period or two of [0, n): a mask for repeating powers of two.
int wrapNear(int i, int n, Wrap mode) {
  if (mode == Wrap::Repeat && (n & (n - 1)) == 0) return i & (n - 1);
  return wrapTexel(i, n, mode);
}

// bilinear in float for the footprint-filtered lookups, which take several per hit: the same
// texels and weights up to float rounding of the coordinate, where |st · size| < 2^23 (the
// exact double path otherwise, and for NaN).
glm::vec4 bilinearFast(const LevelView& level, const TextureRef& ref, glm::vec2 st) {
  const float x = st.x * float(level.width) - 0.5f, y = st.y * float(level.height) - 0.5f;
  if (!(std::abs(x) < 8388608.0f && std::abs(y) < 8388608.0f)) return bilinear(level, ref, st);
  const float fx = std::floor(x), fy = std::floor(y);
  const int x0 = int(fx), y0 = int(fy);
  const float ax = x - fx, ay = y - fy;
  const int xa = wrapNear(x0, level.width, ref.wrapS),
            xb = wrapNear(x0 + 1, level.width, ref.wrapS);
  const int ya = wrapNear(y0, level.height, ref.wrapT),
            yb = wrapNear(y0 + 1, level.height, ref.wrapT);
  const glm::vec4* rowA = level.texels + size_t(ya) * size_t(level.width);
  const glm::vec4* rowB = level.texels + size_t(yb) * size_t(level.width);
  const glm::vec4 top = rowA[xa] * (1.0f - ax) + rowA[xb] * ax;
  const glm::vec4 bottom = rowB[xa] * (1.0f - ax) + rowB[xb] * ax;
  return top * (1.0f - ay) + bottom * ay;
}

glm::vec4 filteredFast(const LevelView& level, const TextureRef& ref, glm::vec2 st, TexelFilter f) {
  return f == TexelFilter::Nearest ? nearest(level, ref, st) : bilinearFast(level, ref, st);
}

}  // namespace

glm::vec4 sampleTexture(const TextureImage& image, const TextureRef& ref, glm::vec2 uv) {
  if (image.width <= 0 || image.height <= 0) return glm::vec4(1.0f);
  return bilinear(mipLevel(image, 0), ref, transformUv(ref, uv));
}

namespace {

// The footprint's two derivative vectors in level-0 texels, after the reference's transform.
void texelFootprint(const TextureImage& image, const TextureRef& ref, const UvFootprint& footprint,
                    glm::vec2& dx, glm::vec2& dy) {
  const glm::mat2 linear(glm::vec2(ref.uvTransform[0]), glm::vec2(ref.uvTransform[1]));
  const glm::vec2 size(float(image.width), float(image.height));
  dx = linear * footprint.dx * size;
  dy = linear * footprint.dy * size;
}

float levelOf(float rho2) {
  return rho2 > 0.0f ? 0.5f * std::log2(rho2) : -std::numeric_limits<float>::infinity();
}

// The longer vector's squared length; +∞ where either is NaN (an infinite footprint times the
// transform's zeros): such a footprint reads the coarsest level.
float majorSquared(const glm::vec2& dx, const glm::vec2& dy) {
  const float a = glm::dot(dx, dx), b = glm::dot(dy, dy);
  if (std::isnan(a) || std::isnan(b)) return std::numeric_limits<float>::infinity();
  return std::max(a, b);
}

// One lookup at level λ (minified) by the sampler's minFilter and mipFilter.
glm::vec4 minified(const TextureImage& image, const TextureRef& ref, glm::vec2 st, float lambda,
                   MipFilter mip) {
  if (mip == MipFilter::None) return filteredFast(mipLevel(image, 0), ref, st, ref.minFilter);
  const float top = float(image.levelCount() - 1);
  if (mip == MipFilter::Nearest) {
    const int level = int(std::min(std::floor(lambda + 0.5f), top));
    return filteredFast(mipLevel(image, level), ref, st, ref.minFilter);
  }
  if (!(lambda < top)) return filteredFast(mipLevel(image, int(top)), ref, st, ref.minFilter);
  const float base = std::floor(lambda), blend = lambda - base;
  const glm::vec4 a = filteredFast(mipLevel(image, int(base)), ref, st, ref.minFilter);
  const glm::vec4 b = filteredFast(mipLevel(image, int(base) + 1), ref, st, ref.minFilter);
  return a * (1.0f - blend) + b * blend;
}

}  // namespace

float mipLevelOf(const TextureImage& image, const TextureRef& ref, const UvFootprint& footprint) {
  glm::vec2 dx, dy;
  texelFootprint(image, ref, footprint, dx, dy);
  return levelOf(majorSquared(dx, dy));
}

glm::vec4 sampleTexture(const TextureImage& image, const TextureRef& ref, glm::vec2 uv,
                        const UvFootprint& footprint, bool mipmapAlways) {
  if (image.width <= 0 || image.height <= 0) return glm::vec4(1.0f);
  const glm::vec2 st = transformUv(ref, uv);
  glm::vec2 dx, dy;
  texelFootprint(image, ref, footprint, dx, dy);
  const float major2 = majorSquared(dx, dy);
  const float lambda = levelOf(major2);
  if (!(lambda > 0.0f)) return filtered(mipLevel(image, 0), ref, st, ref.magFilter);
  const MipFilter mip =
      mipmapAlways && ref.mipFilter == MipFilter::None ? MipFilter::Linear : ref.mipFilter;
  if (mip == MipFilter::None) return minified(image, ref, st, lambda, mip);
  // Anisotropic: an elongated footprint (a surface seen at a grazing angle) is covered by up to
  // kMaxProbes lookups along its major axis, each at the level of the major axis's length over
  // their count, so the minor axis keeps its detail instead of blurring to the major one's.
  const float minor2 = std::min(glm::dot(dx, dx), glm::dot(dy, dy));
  // (an infinite footprint makes the ratio NaN: the most probes, never a NaN converted to int)
  const float ratio = minor2 > 0.0f ? std::sqrt(major2 / minor2) : float(kMaxProbes);
  const int probes = !(ratio < float(kMaxProbes)) ? kMaxProbes
                     : ratio < 2.0f               ? 1
                                                  : int(std::ceil(ratio));
  if (probes == 1) return minified(image, ref, st, lambda, mip);
  const glm::vec2 axis = glm::dot(dx, dx) >= glm::dot(dy, dy) ? footprint.dx : footprint.dy;
  const glm::mat2 linear(glm::vec2(ref.uvTransform[0]), glm::vec2(ref.uvTransform[1]));
  const glm::vec2 step = linear * axis / float(probes);
  const float level = lambda - std::log2(float(probes));
  glm::vec4 sum(0.0f);
  for (int i = 0; i < probes; ++i)
    sum += minified(image, ref, st + (float(i) + 0.5f - 0.5f * float(probes)) * step, level, mip);
  return sum / float(probes);
}

float srgbToLinear(float c) {
  if (!(c > 0.0f)) return 0.0f;
  if (c >= 1.0f) return 1.0f;
  return c <= 0.04045f ? c / 12.92f : float(std::pow((double(c) + 0.055) / 1.055, 2.4));
}

}  // namespace rt
