// A deterministic orthonormal tangent pair for a unit normal (Duff et al. 2017).
#pragma once

#include <cmath>

#include <glm/vec3.hpp>

namespace rt {

inline void tangentFrame(const glm::vec3& n, glm::vec3& t1, glm::vec3& t2) {
  const float sign = std::copysign(1.0f, n.z);
  const float a = -1.0f / (sign + n.z);
  const float b = n.x * n.y * a;
  t1 = glm::vec3(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x);
  t2 = glm::vec3(b, sign + n.y * n.y * a, -n.y);
}

}  // namespace rt
