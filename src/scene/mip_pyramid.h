// Mip pyramids: each level a box-filtered half of the one above, so that a lookup whose footprint
// covers many texels reads their mean from one level instead of aliasing on level 0.
#pragma once

#include "texture.h"

namespace rt {

// Fills image.mips with levels 1 … L, L = floor(log2(max(width, height))), the last 1 × 1. Level k
// is max(1, ⌊w/2^k⌋) × max(1, ⌊h/2^k⌋). Every texel of a level is the mean of its parents: the 2 ×
// 2 block below it, widened to 3 along a direction whose parent size is odd for the level's last
// texel in that direction (so every parent texel counts, with equal weight within its child), and
// narrowed to 1 along a direction already 1 texel wide. Replaces any pyramid already built.
// Throws bad_alloc (at most a third of level 0's texels more).
void buildMipPyramid(TextureImage& image);

// The texels of image's level `level` (0: the image itself), its width and height.
struct LevelView {
  const glm::vec4* texels;
  int width, height;
};
LevelView mipLevel(const TextureImage& image, int level);

}  // namespace rt
