// A float RGB image in linear colour; row 0 is the top.
#pragma once

#include <vector>

#include "color.h"

namespace rt {

struct Framebuffer {
  int width = 0;
  int height = 0;
  std::vector<Color> pixels;  // width × height, row-major from the top row

  Framebuffer() = default;
  Framebuffer(int w, int h) : width(w), height(h), pixels(size_t(w) * size_t(h), Color(0.0f)) {}
  Color& at(int x, int y) { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
  const Color& at(int x, int y) const { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
};

}  // namespace rt
