// Distance attenuation of point lights.
#pragma once

#include <algorithm>

#include <glm/vec3.hpp>

namespace rt::shade {

// f(d) = min(1, 1 / (a + b·d + c·d²)); coefficients (a, b, c) in abc.
inline float lightAttenuation(const glm::vec3& abc, float d) {
  const float denominator = abc.x + abc.y * d + abc.z * d * d;
  return denominator <= 1.0f ? 1.0f : 1.0f / denominator;
}

// The same without the clamp: 1 / (a + b·d + c·d²), as glTF's inverse-square lights fall off
// (brighter than the source's intensity closer than d = 1). Infinite at a zero denominator.
inline float lightAttenuationUnclamped(const glm::vec3& abc, float d) {
  return 1.0f / (abc.x + abc.y * d + abc.z * d * d);
}

// glTF's recommended window for a light's `range`: clamp(1 − (d/range)⁴, 0, 1).
inline float rangeWindow(float d, float range) {
  const float r = d / range;
  return std::clamp(1.0f - (r * r) * (r * r), 0.0f, 1.0f);
}

// glTF's spot cone: the square of clamp((cos θ − cos outer) / (cos inner − cos outer), 0, 1),
// θ the angle from the cone's axis; the difference floored at 0.001 as the spec suggests.
inline float spotFalloff(float cosTheta, float cosInner, float cosOuter) {
  const float ramp =
      std::clamp((cosTheta - cosOuter) / std::max(0.001f, cosInner - cosOuter), 0.0f, 1.0f);
  return ramp * ramp;
}

}  // namespace rt::shade
