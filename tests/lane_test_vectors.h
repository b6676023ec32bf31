// Inputs the lane routines' tests share: vectors that reach the cases where the order of float
// operations and the signs of zeros show in the bits.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>
#include <random>
#include <span>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "surface_interaction.h"

namespace rt::test {

inline bool sameBits(float a, float b) {
  return std::bit_cast<uint32_t>(a) == std::bit_cast<uint32_t>(b);
}
inline bool sameBits(const glm::vec3& a, const glm::vec3& b) {
  return sameBits(a.x, b.x) && sameBits(a.y, b.y) && sameBits(a.z, b.z);
}

// Every member of two surface interactions, bit for bit.
inline bool sameBits(const rt::SurfaceInteraction& a, const rt::SurfaceInteraction& b) {
  const auto bits = [](const auto& v) {
    std::vector<unsigned char> out(sizeof(v));
    std::memcpy(out.data(), &v, sizeof(v));
    return out;
  };
  return bits(a.p) == bits(b.p) && bits(a.pError) == bits(b.pError) && bits(a.ng) == bits(b.ng) &&
         bits(a.ns) == bits(b.ns) && bits(a.nsExact) == bits(b.nsExact) &&
         bits(a.pattern) == bits(b.pattern) && bits(a.vertexColor) == bits(b.vertexColor) &&
         bits(a.uv[0]) == bits(b.uv[0]) && bits(a.uv[1]) == bits(b.uv[1]) && a.mesh == b.mesh &&
         a.prim == b.prim && bits(a.b1) == bits(b.b1) && bits(a.b2) == bits(b.b2) &&
         a.material == b.material && a.objectId == b.objectId;
}

// Runs a lane routine (sphereInteractions, triangleInteractions) on rays[k] hitting hits[k], every
// output first filled with a value it must overwrite, and compares each interaction's bits with
// the scalar surfaceInteraction's: the index of the first that differs, or hits.size().
inline size_t firstLaneMismatch(const rt::Scene& scene, std::span<const rt::Ray> rays,
                                std::span<const rt::Hit> hits,
                                void (*lanes)(const rt::Scene&, std::span<const rt::HitRef>)) {
  std::vector<rt::SurfaceInteraction> out(hits.size());
  std::vector<rt::HitRef> refs;
  for (size_t k = 0; k < hits.size(); ++k) {
    out[k].objectId = 12345;  // overwritten
    refs.push_back({&rays[k], &hits[k], &out[k]});
  }
  lanes(scene, refs);
  for (size_t k = 0; k < hits.size(); ++k)
    if (!sameBits(out[k], rt::surfaceInteraction(scene, rays[k], hits[k]))) return k;
  return hits.size();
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
