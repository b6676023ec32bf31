// Snell's law, and the weights of the secondary rays (split by shade::fresnelWeights).
#pragma once

#include <cmath>
#include <optional>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace rt::shade {

// Refracts d through a surface with normal n facing against d (dot(d, n) ≤ 0), with
// eta = η_i / η_t. Empty past the critical angle (total internal reflection). Neither vector need
// be unit length. Worked in double, and meant to be fed a double direction: a ray leaving glass
// near grazing turns a direction error δ inside into η·cos θ_i / cos θ_t · δ outside (64× at 89°
// entry for η = 1.5), so a direction rounded to float between two faces cannot come out of a
// parallel slab within 1e-6 rad (stability case S9). The tangential part is η times the incident
// one, as Snell's law says, and the normal part completes the unit vector.
inline std::optional<glm::dvec3> refract(glm::dvec3 d, glm::dvec3 n, double eta) {
  d /= std::sqrt(glm::dot(d, d));
  n /= std::sqrt(glm::dot(n, n));
  const double cosI = -glm::dot(d, n);
  const glm::dvec3 tangential = eta * (d + cosI * n);
  const double sin2T = glm::dot(tangential, tangential);
  if (!(sin2T <= 1.0)) return std::nullopt;        // NaN too (a zero normal)
  return tangential - std::sqrt(1.0 - sin2T) * n;  // cos θ_t is exactly 0 at the critical angle
}

template <class Color>
struct SecondaryWeights {
  Color reflect;
  Color transmit;
};

}  // namespace rt::shade
