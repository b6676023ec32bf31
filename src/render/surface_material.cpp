#include "surface_material.h"

#include <algorithm>
#include <cmath>

#include "coverage.h"
#include "texture_sampling.h"

namespace rt {

namespace {

// The box-filtered checker: over a separable box, the mean of the product of ±1 parities is the
// product of their means, each axis's box as wide as the footprint's spread along it (the width of
// the box with the same variance as the pixel's parallelogram projected on the axis).
Color filteredChecker(const Material& m, const glm::vec3& pattern, bool planar,
                      const SurfaceDifferentials& f) {
  const double s = m.checker->size;
  double sign = 1.0;
  for (int axis = 0; axis < (planar ? 2 : 3); ++axis) {
    const double x = double(pattern[axis]) / s;
    if (!std::isfinite(x)) continue;  // as the point checker: an even cell
    const double dx = f.dpatterndx[axis], dy = f.dpatterndy[axis];  // squares of floats fit double
    const double width = std::sqrt(dx * dx + dy * dy) / s;
    sign *= 1.0 - 2.0 * oddCellShare(x, std::isfinite(width) ? width : 1e30);
  }
  const float flipped = float(0.5 * (1.0 - sign));
  return m.diffuse * (1.0f - flipped) + m.checker->color * flipped;
}

Color checkered(const Material& m, const glm::vec3& pattern, bool planar,
                const SurfaceDifferentials* footprint) {
  if (!m.checker) return m.diffuse;
  if (footprint) return filteredChecker(m, pattern, planar, *footprint);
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
// coordinates are missing (the factor alone then applies, as glTF says of absent textures). An
// analytic shape or plane has TEXCOORD_0 alone, its parameterisation's (shape_uv.h).
glm::vec4 lookup(const Scene& scene, const SurfaceInteraction& si, const TextureRef& ref,
                 const SurfaceDifferentials* footprint) {
  if (!ref.valid() || size_t(ref.image) >= scene.images.size()) return glm::vec4(1.0f);
  const int set = ref.texCoord & 1;
  if (si.mesh ? si.mesh->texcoords[set].empty() : set != 0) return glm::vec4(1.0f);
  const TextureImage& image = scene.images[size_t(ref.image)];
  if (!footprint) return sampleTexture(image, ref, si.uv[set]);
  return sampleTexture(image, ref, si.uv[set], {footprint->duvdx[set], footprint->duvdy[set]},
                       scene.render.textureFilter == TextureFiltering::Mipmap);
}

// glTF's material rule at one hit, with the texture's metal m and roughness r
// (docs/scene-format.md): what convertMaterial computes from the factors alone, before the base
// colour texture applies.
void applyMetallicRoughness(const Material& m, float metal, float rough,
                            const SurfaceInteraction& si, SurfaceMaterial& s) {
  metal = std::clamp(metal, 0.0f, 1.0f);
  const double r = std::clamp(double(rough), 0.0, 1.0);
  s.kd = m.baseColorFactor * (1.0f - metal) * (1.0f - m.transmissionFactor) * si.vertexColor;
  s.ks = 0.04f * (1.0f - metal) + metal * m.baseColorFactor;
  s.kr = metal * m.baseColorFactor;
  s.shininess = float(std::clamp(2.0 / std::max(r * r * r * r, 1e-4) - 2.0, 1.0, 1e4));
}

}  // namespace

double oddCellShare(double x, double width) {
  // ∫₀^u parity(floor(v)) dv = floor(u/2) + max(0, u − 2·floor(u/2) − 1); x is first brought into
  // [0, 2) (the parity's period, exactly) so that the difference below loses nothing to x's size.
  const double x0 = x - 2.0 * std::floor(0.5 * x);
  if (!(width > 1e-12)) return x0 >= 1.0 ? 1.0 : 0.0;
  if (width >= 1e12) return 0.5;
  const auto integral = [](double u) {
    const double h = std::floor(0.5 * u);
    return h + std::max(0.0, u - 2.0 * h - 1.0);
  };
  return (integral(x0 + 0.5 * width) - integral(x0 - 0.5 * width)) / width;
}

bool filteredMaterial(const Material& m) { return m.checker || m.textured(); }

bool uniformDiffuse(const Material& m, const TriangleMesh& mesh) {
  return !m.checker && !m.diffuseTexture.valid() && !m.metallicRoughnessTexture.valid() &&
         mesh.colors.empty() && m.alphaMode != AlphaMode::Blend;
}

namespace {

// evaluateMaterial's textures and coverage, after the factors: out of line, so that a material
// with neither keeps a lean call.
[[gnu::noinline]] void applyTexturesAndCoverage(const Scene& scene, const SurfaceInteraction& si,
                                                const Material& m, SurfaceMaterial& s,
                                                const SurfaceDifferentials* footprint) {
  if (m.metallicRoughnessTexture.valid()) {
    const glm::vec4 mr = lookup(scene, si, m.metallicRoughnessTexture, footprint);
    applyMetallicRoughness(m, m.metallicFactor * mr.b, m.roughnessFactor * mr.g, si, s);
  }
  float alpha = m.alpha;
  if (m.diffuseTexture.valid()) {
    const glm::vec4 base = lookup(scene, si, m.diffuseTexture, footprint);
    s.kd *= Color(base);
    s.kr *= Color(base);  // metals: the mirror is tinted by the base colour
    alpha *= base.a;
  }
  if (m.emissionTexture.valid()) s.ke *= Color(lookup(scene, si, m.emissionTexture, footprint));
  if (m.unlit) s.ke *= si.vertexColor;  // the base colour, COLOR_0 included, is what shows
  s.ka = m.ambient.value_or(s.kd);
  if (m.occlusionTexture.valid()) {
    const float occlusion = lookup(scene, si, m.occlusionTexture, footprint).r;
    s.ka *= 1.0f + m.occlusionStrength * (occlusion - 1.0f);
  }
  if (m.alphaMode == AlphaMode::Blend) {
    s.kd *= alpha;
    s.ks *= alpha;
    s.kr *= alpha;
    s.ke *= alpha;
    s.ka *= alpha;
    s.kt = transmitWithCoverage(m, alpha);
  }
}

}  // namespace

void evaluateMaterial(const Scene& scene, const SurfaceInteraction& si, bool planar,
                      SurfaceMaterial& s, const SurfaceDifferentials* footprint) {
  const Material& m = scene.materials[si.material];
  s.kd = checkered(m, si.pattern, planar, footprint) * si.vertexColor;
  s.ks = m.specular;
  s.kr = m.reflect;
  s.kt = m.transmit;
  s.ke = m.emission;
  s.shininess = m.shininess;
  if (m.metallicRoughnessTexture.valid() || m.diffuseTexture.valid() || m.emissionTexture.valid() ||
      m.occlusionTexture.valid() || m.alphaMode == AlphaMode::Blend) {
    applyTexturesAndCoverage(scene, si, m, s, footprint);
    return;
  }
  if (m.unlit) s.ke *= si.vertexColor;  // the base colour, COLOR_0 included, is what shows
  s.ka = m.ambient.value_or(s.kd);
}

}  // namespace rt
