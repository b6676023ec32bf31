// Texture data as the scene holds it: decoded images and the references materials make to them.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec4.hpp>

namespace rt {

// A decoded image in linear float RGBA, row 0 at the top (glTF's v = 0). Colour channels of
// sRGB-encoded sources (glTF's baseColor and emissive textures) are already decoded to linear;
// alpha is linear in every source.
struct TextureImage {
  int width = 0;
  int height = 0;
  std::vector<glm::vec4> texels;  // width × height, row-major
};

// glTF sampler wrap modes (the values are glTF's).
enum class Wrap : uint16_t { Repeat = 10497, ClampToEdge = 33071, MirroredRepeat = 33648 };

// A material's use of an image: which one, which texture-coordinate set, how coordinates wrap,
// and the KHR_texture_transform as a 3×3 affine matrix on (u, v, 1).
struct TextureRef {
  int32_t image = -1;    // into Scene::images; −1: no texture
  uint8_t texCoord = 0;  // TEXCOORD_0 or TEXCOORD_1
  Wrap wrapS = Wrap::Repeat;
  Wrap wrapT = Wrap::Repeat;
  glm::mat3 uvTransform{1.0f};  // uv' = (uvTransform · (u, v, 1)).xy

  bool valid() const { return image >= 0; }
};

}  // namespace rt
