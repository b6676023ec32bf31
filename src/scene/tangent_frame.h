// A deterministic orthonormal tangent pair for a unit normal (Duff et al. 2017).
#pragma once

#include <cmath>

#include <glm/vec3.hpp>

namespace rt {

// In float for rendering, in double where a caller works in double (geometry/shape_uv.h).
template <class T>
inline void tangentFrame(const glm::vec<3, T>& n, glm::vec<3, T>& t1, glm::vec<3, T>& t2) {
  const T sign = std::copysign(T(1), n.z);
  const T a = T(-1) / (sign + n.z);
  const T b = n.x * n.y * a;
  t1 = glm::vec<3, T>(T(1) + sign * n.x * n.x * a, sign * b, -sign * n.x);
  t2 = glm::vec<3, T>(b, sign + n.y * n.y * a, -n.y);
}

}  // namespace rt
