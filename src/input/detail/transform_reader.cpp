#include "transform_reader.h"

#include "scene_keys.h"

#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

namespace rt {

namespace {

// Finite and within float range (asFloat's checks), kept in double: a transform's numbers are
// composed in double, so a large translation written in the file is not rounded to float first.
double finiteNumber(const JsonValue& v) {
  v.asFloat();
  return v.json().get<double>();
}

glm::dmat4 translation(const glm::dvec3& t) {
  glm::dmat4 m(1.0);
  m[3] = glm::dvec4(t, 1.0);
  return m;
}

// Rodrigues' rotation about a unit axis, right-handed, in degrees.
glm::dmat4 rotation(const glm::dvec3& axis, double degrees) {
  const double a = degrees * std::numbers::pi / 180.0;
  const double c = std::cos(a), s = std::sin(a), k = 1.0 - c;
  const glm::dvec3 u = axis;
  glm::dmat4 m(1.0);
  m[0] = glm::dvec4(c + u.x * u.x * k, u.y * u.x * k + u.z * s, u.z * u.x * k - u.y * s, 0.0);
  m[1] = glm::dvec4(u.x * u.y * k - u.z * s, c + u.y * u.y * k, u.z * u.y * k + u.x * s, 0.0);
  m[2] = glm::dvec4(u.x * u.z * k + u.y * s, u.y * u.z * k - u.x * s, c + u.z * u.z * k, 0.0);
  return m;
}

glm::dmat4 readStep(const JsonValue& step) {
  step.expectObject();
  step.allowKeys(scene_keys::kTransformStep);
  const auto members = step.members();
  if (members.size() != 1)
    step.fail("a transform step has exactly one of translate, rotate, scale, matrix");
  const auto& [key, value] = members.front();
  if (key == "translate") return translation(value.asDVec3());
  if (key == "rotate") {
    if (value.arraySize() != 2) value.fail("rotate is [[x, y, z], degrees]");
    const JsonValue axisValue = value.element(0);
    const glm::dvec3 axis(axisValue.asVec3());
    if (glm::length(axis) == 0.0) axisValue.fail("the rotation axis must be non-zero");
    return rotation(glm::normalize(axis), finiteNumber(value.element(1)));
  }
  if (key == "scale") {
    glm::dvec3 s;
    if (value.json().is_number())
      s = glm::dvec3(finiteNumber(value));
    else
      s = glm::dvec3(value.asVec3());
    if (s.x == 0.0 || s.y == 0.0 || s.z == 0.0) value.fail("scale factors must be non-zero");
    glm::dmat4 m(1.0);
    m[0][0] = s.x, m[1][1] = s.y, m[2][2] = s.z;
    return m;
  }
  // matrix: 4 rows of 4, row-major as written; glm is column-major.
  if (value.arraySize() != 4) value.fail("matrix is 4 rows of 4 numbers");
  glm::dmat4 m(0.0);
  for (size_t r = 0; r < 4; ++r) {
    const JsonValue row = value.element(r);
    if (row.arraySize() != 4) row.fail("a matrix row has 4 numbers");
    for (size_t c = 0; c < 4; ++c) m[c][r] = finiteNumber(row.element(c));
  }
  if (m[0][3] != 0.0 || m[1][3] != 0.0 || m[2][3] != 0.0 || m[3][3] != 1.0)
    value.element(3).fail("the last row must be [0, 0, 0, 1]: only affine transforms");
  return m;
}

}  // namespace

glm::dmat4 readTransform(const JsonValue& object) {
  const auto list = object.find("transform");
  if (!list) return glm::dmat4(1.0);
  glm::dmat4 worldFromObject(1.0);
  const size_t n = list->arraySize();
  for (size_t i = 0; i < n; ++i) worldFromObject = readStep(list->element(i)) * worldFromObject;
  const double det = glm::determinant(glm::dmat3(worldFromObject));
  // Singular, or so nearly that the inverse (for rays and normals) would be meaningless.
  double scale = 0.0;
  for (int c = 0; c < 3; ++c) scale = std::max(scale, glm::length(glm::dvec3(worldFromObject[c])));
  if (!std::isfinite(det) || !(std::abs(det) > 1e-12 * scale * scale * scale))
    list->fail("the transform is singular (determinant " + std::to_string(det) + ")");
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 3; ++r)
      if (!(std::abs(worldFromObject[c][r]) <= 1e18))
        list->fail("the transform's entries exceed 1e18");
  return worldFromObject;
}

}  // namespace rt
