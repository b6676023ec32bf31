// Beer–Lambert absorption for rays travelling inside a translucent object: the radiance a ray
// brings back from a surface it meets from the inside has crossed the object's interior.
#pragma once

#include <glm/geometric.hpp>

#include "absorption.h"
#include "ray.h"
#include "scene.h"

namespace rt {

// The factor on the radiance of `ray`, which meets a surface of material m at t, the surface's
// geometric normal ng and the ray's unit direction d deciding the side as the refraction does:
// from the inside (ng·d ≥ 0) the ray has travelled t·|direction| inside the object. From the
// outside, 1. Nothing knows the medium of a ray that meets no surface: one leaving an open
// absorbing mesh through its open side sees the background unattenuated (a closed object always
// gives the exit hit), and a ray inside one object that meets another from outside is attenuated
// by neither on that stretch.
inline Color interiorAbsorption(const Material& m, const glm::vec3& ng, const glm::vec3& d,
                                const Ray& ray, float t) {
  if (glm::dot(ng, d) < 0.0f) return Color(1.0f);
  const double distance = double(t) * glm::length(glm::dvec3(ray.direction));
  return beerLambert(absorptionCoefficient(m), distance);
}

}  // namespace rt
