#include "surface_material.h"

#include <cmath>

#include "coverage.h"
#include "texture_sampling.h"

namespace rt {

namespace {

Color checkered(const Material& m, const glm::vec3& pattern, bool planar) {
  if (!m.checker) return m.diffuse;
  // Parity of each cell index in double, so no cell index overflows an integer: half an odd
  // integer has fraction 0.5, half an even one 0 (both exact; past 2^53 every double is even).
  const double s = m.checker->size;
  const auto odd = [s](float coordinate) {
    const double half = 0.5 * std::floor(double(coordinate) / s);
    return std::isfinite(half) && half - std::floor(half) == 0.5;
  };
  const bool flip = (odd(pattern.x) != odd(pattern.y)) != (!planar && odd(pattern.z));
  return flip ? m.checker->color : m.diffuse;
}

// A texture's value at the hit, or white where the reference, its image or the mesh's texture
// coordinates are missing (the factor alone then applies, as glTF says of absent textures).
glm::vec4 lookup(const Scene& scene, const SurfaceInteraction& si, const TextureRef& ref) {
  if (!ref.valid() || size_t(ref.image) >= scene.images.size() || !si.mesh) return glm::vec4(1.0f);
  if (si.mesh->texcoords[ref.texCoord & 1].empty()) return glm::vec4(1.0f);
  return sampleTexture(scene.images[size_t(ref.image)], ref, si.uv[ref.texCoord & 1]);
}

}  // namespace

bool uniformDiffuse(const Material& m, const TriangleMesh& mesh) {
  return !m.checker && !m.diffuseTexture.valid() && mesh.colors.empty() &&
         m.alphaMode != AlphaMode::Blend;
}

void evaluateMaterial(const Scene& scene, const SurfaceInteraction& si, bool planar,
                      SurfaceMaterial& s) {
  const Material& m = scene.materials[si.material];
  s.kd = checkered(m, si.pattern, planar) * si.vertexColor;
  s.ks = m.specular;
  s.kr = m.reflect;
  s.kt = m.transmit;
  s.ke = m.emission;
  float alpha = m.alpha;
  if (m.diffuseTexture.valid()) {
    const glm::vec4 base = lookup(scene, si, m.diffuseTexture);
    s.kd *= Color(base);
    s.kr *= Color(base);  // metals: the mirror is tinted by the base colour
    alpha *= base.a;
  }
  if (m.emissionTexture.valid()) s.ke *= Color(lookup(scene, si, m.emissionTexture));
  if (m.unlit) s.ke *= si.vertexColor;  // the base colour, COLOR_0 included, is what shows
  s.ka = m.ambient.value_or(s.kd);
  if (m.alphaMode == AlphaMode::Blend) {
    s.kd *= alpha;
    s.ks *= alpha;
    s.kr *= alpha;
    s.ke *= alpha;
    s.ka *= alpha;
    s.kt = transmitWithCoverage(m, alpha);
  }
}

}  // namespace rt
