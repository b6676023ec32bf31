// Stateless random numbers keyed by pixel and sample, never by thread, so any schedule of
// tiles gives the same image.
#pragma once

#include <cstdint>

namespace rt {

// PCG's output permutation as a hash (Jarzynski and Olano, JCGT 2020).
inline uint32_t pcgHash(uint32_t v) {
  const uint32_t state = v * 747796405u + 2891336453u;
  const uint32_t word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
  return (word >> 22u) ^ word;
}

// A float in [0, 1) from the top 24 bits.
inline float unitFloat(uint32_t bits) { return float(bits >> 8) * 0x1p-24f; }

struct SampleJitter {
  float dx, dy;  // in [0, 1)
};

inline SampleJitter sampleJitter(uint32_t x, uint32_t y, uint32_t sample) {
  const uint32_t h = pcgHash(x ^ pcgHash(y ^ pcgHash(sample)));
  const uint32_t h2 = pcgHash(h);
  return {unitFloat(h), unitFloat(h2)};
}

}  // namespace rt
