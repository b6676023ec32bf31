#include "mip_pyramid.h"

#include <algorithm>

namespace rt {

namespace {

// The parents [first, first + count) of child index i along a direction of `parent` texels that
// halves to `child` texels: 2 each, 3 for the last child when `parent` is odd, 1 when parent is 1.
void parents(int i, int parent, int child, int& first, int& count) {
  if (parent == 1) {
    first = 0;
    count = 1;
    return;
  }
  first = 2 * i;
  count = (i == child - 1 && parent % 2 == 1) ? 3 : 2;
}

MipLevel halve(const glm::vec4* texels, int width, int height) {
  MipLevel level;
  level.width = std::max(1, width / 2);
  level.height = std::max(1, height / 2);
  level.texels.resize(size_t(level.width) * size_t(level.height));
  for (int y = 0; y < level.height; ++y) {
    int y0, ny;
    parents(y, height, level.height, y0, ny);
    for (int x = 0; x < level.width; ++x) {
      int x0, nx;
      parents(x, width, level.width, x0, nx);
      glm::vec4 sum(0.0f);
      for (int dy = 0; dy < ny; ++dy) {
        const glm::vec4* row = texels + size_t(y0 + dy) * size_t(width) + size_t(x0);
        for (int dx = 0; dx < nx; ++dx) sum += row[dx];
      }
      level.texels[size_t(y) * size_t(level.width) + size_t(x)] = sum / float(nx * ny);
    }
  }
  return level;
}

}  // namespace

void buildMipPyramid(TextureImage& image) {
  image.mips.clear();
  if (image.width <= 0 || image.height <= 0 ||
      image.texels.size() != size_t(image.width) * size_t(image.height))
    return;
  LevelView above = mipLevel(image, 0);
  while (above.width > 1 || above.height > 1) {
    image.mips.push_back(halve(above.texels, above.width, above.height));
    const MipLevel& made = image.mips.back();
    above = {made.texels.data(), made.width, made.height};
  }
}

LevelView mipLevel(const TextureImage& image, int level) {
  if (level <= 0 || image.mips.empty()) return {image.texels.data(), image.width, image.height};
  const MipLevel& m = image.mips[size_t(std::min(level, int(image.mips.size())) - 1)];
  return {m.texels.data(), m.width, m.height};
}

}  // namespace rt
