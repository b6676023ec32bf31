// Arbitrary output variables: first-hit data from one ray through each pixel's centre, written as
// extra EXR channels (Z, N.X N.Y N.Z, albedo.R albedo.G albedo.B, id).
#pragma once

#include <cstdint>
#include <limits>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "color.h"

namespace rt {

struct AovSelection {
  bool z = false, normal = false, albedo = false, id = false;
  bool any() const { return z || normal || albedo || id; }
};

// The channels by name, as rt render --aov and rt.render(aov=...) take them.
inline constexpr const char* kAovChannelList = "z, n, albedo, id";

// Adds the channel `name` (z, n, albedo or id) to `s`; false for any other name.
inline bool addAovChannel(AovSelection& s, std::string_view name) {
  if (name == "z")
    s.z = true;
  else if (name == "n")
    s.normal = true;
  else if (name == "albedo")
    s.albedo = true;
  else if (name == "id")
    s.id = true;
  else
    return false;
  return true;
}

inline constexpr uint32_t kNoObject = 0xffffffffu;

// One pixel's first hit; a miss has infinite Z, zero normal and albedo, and id kNoObject.
struct PixelAov {
  float z = std::numeric_limits<float>::infinity();  // distance along the camera ray
  glm::vec3 normal{0.0f};                            // unit shading normal, facing the camera
  Color albedo{0.0f};                                // k_d at the hit, after the checker
  uint32_t id = kNoObject;                           // the object's index in the scene file
};

struct AovBuffers {
  AovSelection selection;
  int width = 0, height = 0;
  std::vector<PixelAov> pixels;  // row-major from the top row

  PixelAov& at(int x, int y) { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
  const PixelAov& at(int x, int y) const { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
};

}  // namespace rt
