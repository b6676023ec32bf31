// Distance attenuation of point lights.
#pragma once

#include <algorithm>

#include <glm/vec3.hpp>

namespace rt::shade {

// f(d) = min(1, 1 / (a + b·d + c·d²)); coefficients (a, b, c) in abc.
inline float lightAttenuation(const glm::vec3& abc, float d) {
  const float denominator = abc.x + abc.y * d + abc.z * d * d;
  return denominator <= 1.0f ? 1.0f : 1.0f / denominator;
}

}  // namespace rt::shade
