// Beer–Lambert absorption inside translucent objects: the one formula that rays travelling inside
// (render/integrator.cpp) and shadow rays crossing an object (accel/detail/shadow_accumulator.h)
// share.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/exponential.hpp>
#include <glm/vec3.hpp>

#include "scene.h"

namespace rt {

// The absorption coefficient σ = −ln(c) / D per channel, per unit of distance, in double. A
// channel with c = 0 gets float's largest value instead of ∞, so that σ·0 stays 0 (no distance,
// no absorption) while exp(−σ·d) is still 0 for any d > 0 worth the name; c = 1 (or D = ∞) gives 0.
inline glm::dvec3 absorptionCoefficient(const Material& m) {
  constexpr double kLargest = std::numeric_limits<float>::max();
  glm::dvec3 sigma(0.0);
  for (int i = 0; i < 3; ++i) {
    const double s = -std::log(double(m.attenuationColor[i])) / double(m.attenuationDistance);
    sigma[i] = s > 0.0 ? std::min(s, kLargest) : 0.0;  // NaN (c = 0 with D = ∞) too: none
  }
  return sigma;
}

// What light keeps over a distance ≥ 0 inside: exp(−σ·distance) = c^(distance / D) per channel.
inline Color beerLambert(const glm::dvec3& sigma, double distance) {
  return Color(glm::exp(-sigma * distance));
}

}  // namespace rt
