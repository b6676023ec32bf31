// Phong and Blinn-Phong reflection: pure functions of unit vectors.
#pragma once

#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace rt::shade {

// Mirror direction of d about the unit normal n (law of reflection).
inline glm::vec3 reflect(const glm::vec3& d, const glm::vec3& n) {
  return d - 2.0f * glm::dot(d, n) * n;
}
// The same in double: the integrator's mirror rays, whose directions it carries in double.
inline glm::dvec3 reflect(const glm::dvec3& d, const glm::dvec3& n) {
  return d - 2.0 * glm::dot(d, n) * n;
}

// Lambert's cosine term max(0, N·L).
inline float lambert(const glm::vec3& n, const glm::vec3& toLight) {
  return std::max(0.0f, glm::dot(n, toLight));
}

// Phong's specular term max(0, R·V)^n with R = reflect(−L, N); zero when the light is behind.
inline float phongSpecular(const glm::vec3& n, const glm::vec3& toLight, const glm::vec3& toViewer,
                           float shininess) {
  if (glm::dot(n, toLight) <= 0.0f) return 0.0f;
  const float rv = glm::dot(reflect(-toLight, n), toViewer);
  return rv > 0.0f ? std::pow(rv, shininess) : 0.0f;
}

// Blinn's variant (N·H)^n with H the half vector; an exponent near 4n matches Phong's highlight.
inline float blinnSpecular(const glm::vec3& n, const glm::vec3& toLight, const glm::vec3& toViewer,
                           float shininess) {
  if (glm::dot(n, toLight) <= 0.0f) return 0.0f;
  const glm::vec3 h = toLight + toViewer;
  const float len = glm::length(h);
  if (len == 0.0f) return 0.0f;
  const float nh = glm::dot(n, h / len);
  return nh > 0.0f ? std::pow(nh, shininess) : 0.0f;
}

}  // namespace rt::shade
