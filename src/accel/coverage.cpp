#include "coverage.h"

#include "texture_sampling.h"

namespace rt {

float coverageAt(const Scene& scene, const TriangleMesh& mesh, uint32_t prim, float u, float v) {
  const Material& m = scene.materials[mesh.material];
  float alpha = m.alpha;
  const TextureRef& ref = m.diffuseTexture;
  const auto& uvs = mesh.texcoords[ref.texCoord & 1];
  if (ref.valid() && size_t(ref.image) < scene.images.size() && !uvs.empty()) {
    const glm::uvec3 t = mesh.triangles[prim];
    const float w = 1.0f - u - v;
    const glm::vec2 uv = w * uvs[t.x] + u * uvs[t.y] + v * uvs[t.z];
    alpha *= sampleTexture(scene.images[size_t(ref.image)], ref, uv).a;
  }
  return alpha;
}

bool acceptsHit(const Scene& scene, const TriangleMesh& mesh, uint32_t prim, float u, float v) {
  const Material& m = scene.materials[mesh.material];
  return !m.cutout() || coverageAt(scene, mesh, prim, u, v) >= m.alphaCutoff;
}

Color transmitWithCoverage(const Material& m, float alpha) {
  if (m.alphaMode != AlphaMode::Blend) return m.transmit;
  return Color(1.0f) - alpha * (Color(1.0f) - m.transmit);
}

Color transmitAt(const Scene& scene, const TriangleMesh& mesh, uint32_t prim, float u, float v) {
  const Material& m = scene.materials[mesh.material];
  if (m.alphaMode != AlphaMode::Blend) return m.transmit;
  return transmitWithCoverage(m, coverageAt(scene, mesh, prim, u, v));
}

}  // namespace rt
