// Texture data as the scene holds it: decoded images and the references materials make to them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <new>
#include <utility>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec4.hpp>

namespace rt {

// Storage for texels of `bytes` bytes: operator new's for small images; a larger one is aligned
// to 2 MiB and marked for transparent huge pages, since filling 64 MB (a 2048² texture) took
// 16,384 page faults and 50 ms here, and 32 faults and 10 ms with huge pages. Throws bad_alloc.
void* allocateTexelStorage(size_t bytes);
void freeTexelStorage(void* storage, size_t bytes) noexcept;

// The allocator of texel vectors: that storage, and texels default-initialised (not zeroed
// before the decoder writes them: vector::resize leaves their values unspecified).
template <class T>
struct TexelAllocator {
  using value_type = T;
  TexelAllocator() = default;
  template <class U>
  TexelAllocator(const TexelAllocator<U>&) noexcept {}
  T* allocate(size_t n) {
    if (n > size_t(-1) / sizeof(T)) throw std::bad_alloc();
    return static_cast<T*>(allocateTexelStorage(n * sizeof(T)));
  }
  void deallocate(T* p, size_t n) noexcept { freeTexelStorage(p, n * sizeof(T)); }
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
  template <class U>
  bool operator==(const TexelAllocator<U>&) const noexcept {
    return true;
  }
};

using TexelVector = std::vector<glm::vec4, TexelAllocator<glm::vec4>>;

// One level of a mip pyramid: half its parent's size in each direction (rounded down, at least 1).
struct MipLevel {
  int width = 0;
  int height = 0;
  TexelVector texels;  // width × height, row-major
};

// A decoded image in linear float RGBA, row 0 at the top (glTF's v = 0). Colour channels of
// sRGB-encoded sources (glTF's baseColor and emissive textures) are already decoded to linear;
// alpha is linear in every source.
struct TextureImage {
  int width = 0;
  int height = 0;
  TexelVector texels;  // width × height, row-major: the pyramid's level 0
  // Levels 1 … down to 1 × 1 (scene/mip_pyramid.h), built once after loading; empty until then.
  std::vector<MipLevel> mips;

  int levelCount() const { return 1 + int(mips.size()); }
};

// glTF sampler wrap modes (the values are glTF's).
enum class Wrap : uint16_t { Repeat = 10497, ClampToEdge = 33071, MirroredRepeat = 33648 };

// How a sampler picks texels (glTF's magFilter and minFilter): within a level, the nearest texel or
// the bilinear blend; across levels (minification only), none (level 0 alone), the nearest level
// or the blend of the two nearest (trilinear with bilinear texels).
enum class TexelFilter : uint8_t { Linear, Nearest };
enum class MipFilter : uint8_t { Linear, Nearest, None };

// A material's use of an image: which one, which texture-coordinate set, how coordinates wrap,
// how texels are filtered, and the KHR_texture_transform as a 3×3 affine matrix on (u, v, 1).
struct TextureRef {
  int32_t image = -1;    // into Scene::images; −1: no texture
  uint8_t texCoord = 0;  // TEXCOORD_0 or TEXCOORD_1
  Wrap wrapS = Wrap::Repeat;
  Wrap wrapT = Wrap::Repeat;
  TexelFilter magFilter = TexelFilter::Linear;  // magnified (a footprint under one texel)
  TexelFilter minFilter = TexelFilter::Linear;  // minified, within a level
  MipFilter mipFilter = MipFilter::Linear;      // minified, across levels (glTF: none given)
  glm::mat3 uvTransform{1.0f};                  // uv' = (uvTransform · (u, v, 1)).xy

  bool valid() const { return image >= 0; }
};

}  // namespace rt
