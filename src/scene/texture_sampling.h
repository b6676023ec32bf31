// Texture lookups: bilinear filtering with glTF's wrap modes and KHR_texture_transform. Pure
// functions on decoded images; no decoding and no locks here (everything is decoded before
// rendering starts). No mip filtering: rays carry no footprint.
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

// The reference's transform applied to uv.
glm::vec2 transformUv(const TextureRef& ref, glm::vec2 uv);

// The sRGB transfer function's inverse (IEC 61966-2-1): an encoded value in [0, 1] to linear.
float srgbToLinear(float encoded);

}  // namespace rt
