// Snell's law, and the weights of the secondary rays (split by shade::fresnelWeights).
#pragma once

#include <cmath>
#include <optional>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace rt::shade {

// Refracts the unit direction d through a surface with unit normal n facing against d
// (dot(d, n) ≤ 0), with eta = η_i / η_t. Empty past the critical angle (total internal reflection).
inline std::optional<glm::vec3> refract(const glm::vec3& d, const glm::vec3& n, float eta) {
  const float cosI = -glm::dot(d, n);
  const float sin2T = eta * eta * std::max(0.0f, 1.0f - cosI * cosI);
  if (sin2T > 1.0f) return std::nullopt;
  const float cosT = std::sqrt(std::max(0.0f, 1.0f - sin2T));  // exactly 0 at the critical angle
  return glm::normalize(eta * d + (eta * cosI - cosT) * n);
}

template <class Color>
struct SecondaryWeights {
  Color reflect;
  Color transmit;
};

}  // namespace rt::shade
