// An object's placement in the world: worldFromObject and its inverse, kept in double so that
// moving a ray into object space and a hit back out adds only rounding of the final float.
#pragma once

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>
#include <glm/vec3.hpp>

namespace rt {

class AffineTransform {
 public:
  AffineTransform() = default;  // the identity
  // worldFromObject must be affine (last row 0 0 0 1) and invertible: the loader checks.
  explicit AffineTransform(const glm::dmat4& worldFromObject)
      : worldFromObject_(worldFromObject),
        objectFromWorld_(glm::inverse(worldFromObject)),
        normalFromObject_(glm::transpose(glm::inverse(glm::dmat3(worldFromObject)))),
        identity_(worldFromObject == glm::dmat4(1.0)) {}

  bool identity() const { return identity_; }
  const glm::dmat4& worldFromObject() const { return worldFromObject_; }
  const glm::dmat4& objectFromWorld() const { return objectFromWorld_; }
  double determinant() const { return glm::determinant(glm::dmat3(worldFromObject_)); }

  glm::dvec3 pointToWorld(const glm::dvec3& p) const {
    return glm::dvec3(worldFromObject_ * glm::dvec4(p, 1.0));
  }
  glm::dvec3 pointToObject(const glm::dvec3& p) const {
    return glm::dvec3(objectFromWorld_ * glm::dvec4(p, 1.0));
  }
  glm::dvec3 vectorToObject(const glm::dvec3& v) const { return glm::dmat3(objectFromWorld_) * v; }
  glm::dvec3 vectorToWorld(const glm::dvec3& v) const { return glm::dmat3(worldFromObject_) * v; }
  // Normals go by the inverse transpose (unnormalised).
  glm::dvec3 normalToWorld(const glm::dvec3& n) const { return normalFromObject_ * n; }

  // Bound on |M|·|p| + |translation| per component: the scale of the error the world point of
  // a transformed hit carries, before its rounding to float.
  glm::dvec3 magnitude(const glm::dvec3& p) const {
    const glm::dvec3 a = glm::abs(p);
    glm::dvec3 m;
    for (int r = 0; r < 3; ++r)
      m[r] = std::abs(worldFromObject_[0][r]) * a.x + std::abs(worldFromObject_[1][r]) * a.y +
             std::abs(worldFromObject_[2][r]) * a.z + std::abs(worldFromObject_[3][r]);
    return m;
  }

 private:
  glm::dmat4 worldFromObject_{1.0};
  glm::dmat4 objectFromWorld_{1.0};
  glm::dmat3 normalFromObject_{1.0};
  bool identity_ = true;
};

}  // namespace rt
