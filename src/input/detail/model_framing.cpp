// The default framing and the headlight of a model file given as the scene (the rule:
// docs/scene-format.md, glTF section's Cameras and Lights).
#include "model_framing.h"

#include <algorithm>
#include <numbers>

#include <glm/geometric.hpp>

namespace rt {
namespace {

// The box of what was built: each baked mesh's used vertices, each instance's mesh box through
// its transform.
Bounds3d builtBounds(const Scene& scene) {
  std::vector<Bounds3d> meshBounds;
  Bounds3d box;
  for (const TriangleMesh& m : scene.meshes) {
    meshBounds.push_back(usedBounds(m.positions, m.triangles));
    if (!m.instanced) box.extend(meshBounds.back());
  }
  for (const MeshInstance& inst : scene.instances)
    box.extend(meshBounds[inst.mesh].transformed(inst.transform.worldFromObject()));
  return box;
}

}  // namespace

void frameBuiltGeometry(Scene& scene, double fovDegrees) {
  const Bounds3d box = builtBounds(scene);
  const bool haveBounds = !box.empty();
  // The sum first, not center()'s halves: the two differ only near overflow and underflow.
  const glm::dvec3 center = haveBounds ? (box.lo + box.hi) * 0.5 : glm::dvec3(0.0);
  const double radius = haveBounds ? std::max(glm::length(box.hi - box.lo) * 0.5, 1e-6) : 1.0;
  const double half = fovDegrees * std::numbers::pi / 360.0;
  const double distance = radius / std::sin(half);
  // From the front (+z), raised by atan(1/4) ≈ 14° so that a ground plane is not seen edge-on.
  scene.camera.from = glm::vec3(center + distance * glm::normalize(glm::dvec3(0, 0.25, 1)));
  scene.camera.to = glm::vec3(center);
  scene.camera.up = {0, 1, 0};
  scene.camera.fovY = float(fovDegrees);
}

void addHeadlight(Scene& scene) {
  if (!scene.lights.empty()) return;
  PointLight headlight;
  headlight.position = scene.camera.from;
  headlight.intensity = Color(1.0f);
  headlight.attenuation = {1, 0, 0};
  scene.lights.push_back(headlight);
}

}  // namespace rt
