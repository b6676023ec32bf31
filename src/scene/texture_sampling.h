// Texture lookups: glTF's filters and wrap modes, KHR_texture_transform, and mip filtering from a
// lookup's footprint. Pure functions on decoded images; no decoding and no locks here (everything
// is decoded, and its pyramid built, before rendering starts).
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

#include "texture.h"

namespace rt {

// The texel coordinate a wrap mode maps integer texel index i to, for a row of n texels.
int wrapTexel(int i, int n, Wrap mode);

// Bilinear lookup at texture coordinates uv (before the reference's transform), texel centres at
// (i + 0.5) / width: glTF's and OpenGL's convention. An empty image reads as opaque white.
glm::vec4 sampleTexture(const TextureImage& image, const TextureRef& ref, glm::vec2 uv);

// How texture coordinates change from one pixel to the next: ∂uv/∂x and ∂uv/∂y at the lookup, in
// the mesh's coordinates (before the reference's transform).
struct UvFootprint {
  glm::vec2 dx{0.0f}, dy{0.0f};
};

// The mip level a footprint asks for, λ = log2 ρ with ρ the longer of the two derivative vectors
// in level-0 texels after the reference's transform (OpenGL's rule): 0 for one texel per pixel,
// negative when magnified (−∞ for a point), +∞ for an infinite or NaN one (the coarsest level).
float mipLevelOf(const TextureImage& image, const TextureRef& ref, const UvFootprint& footprint);

// The most lookups one anisotropic footprint takes. Measured on a textured plane seen to the
// horizon at 320 × 240 (bench/texture_filtering.py), the 1-spp error below the unfiltered one's
// was 3.0× with one lookup, 5.5× with 2, 10× with 4 and 15× with 8, and the render time 1.1×,
// 1.8× and 2× the unfiltered render's for 2, 4 and 8.
inline constexpr int kMaxProbes = 2;

// The filtered lookup: magnified (λ ≤ 0), level 0 with the sampler's magFilter; minified, the
// sampler's minFilter within the level λ picks (mipFilter: nearest level, the blend of the two
// around λ, or level 0 alone when the sampler asks for no mipmaps and `mipmapAlways` is false),
// the coarsest level past the pyramid's top. An image without a pyramid reads level 0 only.
// A footprint at least twice as long as it is wide takes N = min(⌈long/short⌉, kMaxProbes)
// such lookups spread evenly along its long axis, each at level λ − log2 N, and their mean.
glm::vec4 sampleTexture(const TextureImage& image, const TextureRef& ref, glm::vec2 uv,
                        const UvFootprint& footprint, bool mipmapAlways);

// The reference's transform applied to uv.
glm::vec2 transformUv(const TextureRef& ref, glm::vec2 uv);

// The sRGB transfer function's inverse (IEC 61966-2-1): an encoded value in [0, 1] to linear.
float srgbToLinear(float encoded);

}  // namespace rt
