// Where an instance of a mesh goes: a shared placement (a node's world, or a JSON object's
// transform) and, for EXT_mesh_gpu_instancing, the instance's own translation, rotation and scale
// after it. A million placements of one mesh cost 56 bytes each here; their worlds are composed
// when asked for, in double.
#pragma once

#include <cmath>
#include <optional>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace rt {

// One GPU instance's T·R·S as the file gives it (float accessors; a normalised byte or short
// rotation is rounded to float once).
struct InstanceTRS {
  glm::vec3 translation{0.0f};
  glm::vec4 rotation{0.0f, 0.0f, 0.0f, 1.0f};  // x, y, z, w; normalised when composed
  glm::vec3 scale{1.0f};
};

inline glm::dmat4 translationMatrix(double x, double y, double z) {
  glm::dmat4 t(1.0);
  t[3] = glm::dvec4(x, y, z, 1.0);
  return t;
}

// The rotation of quaternion (x, y, z, w) normalised; none for the zero quaternion.
// The identity quaternion (+0, +0, +0, 1), which most instances carry, is the identity matrix
// without the arithmetic: the same bits (every product with +0 is +0; 1 − 2·(0 + 0) is 1).
inline std::optional<glm::dmat4> rotationMatrix(double x, double y, double z, double w) {
  if (w == 1.0 && x == 0.0 && y == 0.0 && z == 0.0 && !std::signbit(x) && !std::signbit(y) &&
      !std::signbit(z))
    return glm::dmat4(1.0);
  glm::dquat q(w, x, y, z);
  const double length = glm::length(q);
  if (!(length > 0.0)) return std::nullopt;
  return glm::dmat4(glm::mat3_cast(q / length));
}

inline glm::dmat4 scaleMatrix(double x, double y, double z) {
  glm::dmat4 s(1.0);
  s[0][0] = x;
  s[1][1] = y;
  s[2][2] = z;
  return s;
}

// T·R·S in double, written out (the products with the translation and the diagonal scale are
// exact); the loader refuses a zero rotation, which composes as the identity here.
inline glm::dmat4 trsMatrix(const InstanceTRS& trs) {
  const glm::vec4& r = trs.rotation;
  glm::dmat4 m = rotationMatrix(r.x, r.y, r.z, r.w).value_or(glm::dmat4(1.0));
  for (int c = 0; c < 3; ++c) m[c] *= double(trs.scale[c]);
  m[3] = glm::dvec4(glm::dvec3(trs.translation), 1.0);
  return m;
}

// The inverse of trsMatrix: S⁻¹·Rᵀ, then the translation undone.
inline glm::dmat4 trsInverse(const InstanceTRS& trs) {
  const glm::vec4& r = trs.rotation;
  const glm::dmat4 rotation = rotationMatrix(r.x, r.y, r.z, r.w).value_or(glm::dmat4(1.0));
  glm::dmat4 m(1.0);
  for (int c = 0; c < 3; ++c)
    for (int row = 0; row < 3; ++row) m[c][row] = rotation[row][c] / double(trs.scale[row]);
  const glm::dvec3 t(trs.translation);
  m[3] = glm::dvec4(-(glm::dmat3(m) * t), 1.0);
  return m;
}

}  // namespace rt
