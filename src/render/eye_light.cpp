#include "eye_light.h"

#include <cmath>

#include <glm/geometric.hpp>

#include "surface_interaction.h"
#include "surface_material.h"

namespace rt {

void EyeLightShader::shadeCameraRays(std::span<const Ray> rays, std::span<const Hit> hits,
                                     std::span<Color> out, RayCounters& counters) const {
  counters.camera += rays.size();
  for (size_t i = 0; i < rays.size(); ++i) out[i] = radiance(rays[i], hits[i]);
}

Color EyeLightShader::radiance(const Ray& ray, const Hit& hit) const {
  if (!hit.found()) return scene_.render.background;
  // A baked triangle whose k_d is the material's constant (uniformDiffuse) needs nothing from the
  // scene but that constant: the backend's normal gives the cosine, and the mesh's vertices are
  // never fetched (on a 1M-triangle mesh they are cold). That normal is Embree's float cross
  // product: on a well-shaped triangle within a few ULP of the double one, on a sliver 1e-5 wide
  // and 2 long about 3% off (one 8-bit step), as in Embree's own viewer. |N·D| / (|N| |D|) in
  // double, since |N| (the product of two edges) can pass float's range where the coordinates do
  // not; one square root instead of two normalisations.
  if (hit.kind == ShapeKind::Triangle && hit.instance == kNoInstance && hit.ng != glm::vec3(0.0f)) {
    const TriangleMesh& mesh = scene_.meshes[hit.shape];
    const Material& m = scene_.materials[mesh.material];
    if (uniformDiffuse(m, mesh)) {
      const glm::dvec3 n(hit.ng), d(ray.direction);
      return m.diffuse *
             float(std::abs(glm::dot(n, d)) / std::sqrt(glm::dot(n, n) * glm::dot(d, d)));
    }
  }
  const SurfaceInteraction si = surfaceInteraction(scene_, ray, hit);
  const float cosine = std::abs(glm::dot(si.ng, glm::normalize(ray.direction)));
  return evaluateMaterial(scene_, si, hit.kind == ShapeKind::Plane).kd * cosine;
}

}  // namespace rt
