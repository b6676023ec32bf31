// The default framing and the headlight of a model file given as the scene (the rule:
// docs/scene-format.md, glTF section's Cameras and Lights).
#include "model_framing.h"

#include <algorithm>
#include <cstdio>
#include <numbers>

#include <glm/geometric.hpp>

#include "camera_frame.h"
#include "input_error.h"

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
    box.extend(meshBounds[inst.mesh].transformed(scene.instanceWorld(inst)));
  return box;
}

std::string framingPoint(const glm::dvec3& p) {
  char text[96];
  std::snprintf(text, sizeof text, "[%.4g, %.4g, %.4g]", p.x, p.y, p.z);
  return text;
}

}  // namespace

void frameBuiltGeometry(Scene& scene, double fovDegrees, const std::string& file) {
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
  // Geometry in range can still put the eye out of it (±1e18 puts it 4.5e18 away).
  // (Both in the scene's coordinates, which a re-centred file has relative to scene.origin.)
  if (const auto problem = cameraRayProblem(scene.camera, scene.image.width, scene.image.height))
    throw InputError(file + ": the default framing (the file has no camera) of the geometry " +
                     (haveBounds ? "from " + framingPoint(box.lo) + " to " + framingPoint(box.hi)
                                 : std::string("(none)")) +
                     (scene.origin != glm::dvec3(0.0)
                          ? " (relative to " + framingPoint(scene.origin) + ")"
                          : std::string()) +
                     ": " + *problem + "; give the file a camera");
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
