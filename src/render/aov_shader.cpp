#include "aov_shader.h"

#include <glm/geometric.hpp>

#include "surface_interaction.h"
#include "surface_material.h"

namespace rt {

PixelAov AovShader::shade(const Ray& ray, const Hit& hit) const {
  PixelAov aov;
  if (!hit.found()) return aov;
  const SurfaceInteraction si = surfaceInteraction(scene_, ray, hit);
  const glm::vec3 d = glm::normalize(ray.direction);
  aov.z = hit.t * glm::length(ray.direction);
  aov.normal = glm::dot(si.ns, d) > 0.0f ? -si.ns : si.ns;
  aov.albedo = evaluateMaterial(scene_, si, hit.kind == ShapeKind::Plane).kd;
  aov.id = si.objectId;
  return aov;
}

}  // namespace rt
