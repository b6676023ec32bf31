// Inputs the lane routines' tests share: vectors that reach the cases where the order of float
// operations and the signs of zeros show in the bits.
#pragma once

#include <bit>
#include <cstdint>
#include <random>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace rt::test {

inline bool sameBits(float a, float b) {
  return std::bit_cast<uint32_t>(a) == std::bit_cast<uint32_t>(b);
}
inline bool sameBits(const glm::vec3& a, const glm::vec3& b) {
  return sameBits(a.x, b.x) && sameBits(a.y, b.y) && sameBits(a.z, b.z);
}

// A unit vector; one time in four along an axis, with exact (and sometimes negative) zeros.
inline glm::vec3 randomUnit(std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  if (rng() % 4 == 0) {
    glm::vec3 n(rng() % 2 ? 0.0f : -0.0f, rng() % 2 ? 0.0f : -0.0f, rng() % 2 ? 0.0f : -0.0f);
    n[rng() % 3] = rng() % 2 ? 1.0f : -1.0f;
    return n;
  }
  for (;;) {
    const glm::vec3 v(u(rng), u(rng), u(rng));
    if (glm::dot(v, v) > 1e-4f) return glm::normalize(v);
  }
}

}  // namespace rt::test
