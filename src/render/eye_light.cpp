#include "eye_light.h"

#include <cmath>
#include <experimental/simd>

#include <glm/geometric.hpp>

#include "surface_interaction.h"
#include "surface_material.h"

namespace rt {

namespace {

// libstdc++ 12's AVX-512 square roots and conversions start from _mm512_undefined_*, which GCC
// then reports as used uninitialised.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// radiance()'s cosine |N·D| / sqrt((N·N)(D·D)) in double for the hits `lane` lists (at most one
// block of double lanes), each lane in its operations and order, so with its bits: the square
// roots and divisions of neighbouring rays overlap.
void hitNormalCosines(const Ray* rays, const Hit* hits, const size_t* lane, size_t count,
                      float* cosine) {
  namespace stdx = std::experimental;
  using Lanes = stdx::native_simd<double>;
  const auto gather = [&](auto&& value) {
    return Lanes([&](auto k) { return k < count ? double(value(lane[k])) : 1.0; });
  };
  Lanes n[3], d[3];
  for (int a = 0; a < 3; ++a) {
    n[a] = gather([&](size_t i) { return hits[i].ng[a]; });
    d[a] = gather([&](size_t i) { return rays[i].direction[a]; });
  }
  const Lanes nd = n[0] * d[0] + n[1] * d[1] + n[2] * d[2];
  const Lanes nn = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
  const Lanes dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  const Lanes c = abs(nd) / sqrt(nn * dd);
  for (size_t k = 0; k < count; ++k) cosine[k] = float(c[k]);
}
#pragma GCC diagnostic pop

}  // namespace

EyeLightShader::EyeLightShader(const Scene& scene) : scene_(scene) {
  meshFromNormal_.reserve(scene.meshes.size());
  meshDiffuse_.reserve(scene.meshes.size());
  for (const TriangleMesh& mesh : scene.meshes) {
    meshFromNormal_.push_back(uniformDiffuse(scene.materials[mesh.material], mesh));
    meshDiffuse_.push_back(scene.materials[mesh.material].diffuse);
  }
}

// The hits radiance() shades from the backend's normal alone: baked triangles with a normal, on a
// mesh whose k_d is the material's constant.
bool EyeLightShader::fromHitNormal(const Hit& hit) const {
  return hit.kind == ShapeKind::Triangle && hit.instance == kNoInstance &&
         hit.ng != glm::vec3(0.0f) && meshFromNormal_[hit.shape] != 0;
}

void EyeLightShader::shadeCameraRays(std::span<const Ray> rays, std::span<const Hit> hits,
                                     std::span<Color> out, RayCounters& counters) const {
  counters.camera += rays.size();
  constexpr size_t kWidth = std::experimental::native_simd<double>::size();
  size_t lane[kWidth];
  float cosine[kWidth];
  size_t count = 0;
  const auto flush = [&] {
    hitNormalCosines(rays.data(), hits.data(), lane, count, cosine);
    for (size_t k = 0; k < count; ++k) out[lane[k]] = meshDiffuse_[hits[lane[k]].shape] * cosine[k];
    count = 0;
  };
  for (size_t i = 0; i < rays.size(); ++i) {
    if (!fromHitNormal(hits[i])) {
      out[i] = radiance(rays[i], hits[i]);
      continue;
    }
    lane[count++] = i;
    if (count == kWidth) flush();
  }
  if (count > 0) flush();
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
  if (fromHitNormal(hit)) {
    const glm::dvec3 n(hit.ng), d(ray.direction);
    return meshDiffuse_[hit.shape] *
           float(std::abs(glm::dot(n, d)) / std::sqrt(glm::dot(n, n) * glm::dot(d, d)));
  }
  const SurfaceInteraction si = surfaceInteraction(scene_, ray, hit);
  const float cosine = std::abs(glm::dot(si.ng, glm::normalize(ray.direction)));
  return evaluateMaterial(scene_, si, hit.kind == ShapeKind::Plane).kd * cosine;
}

}  // namespace rt
