#include "normal_mapping.h"

#include <cmath>
#include <optional>

#include <glm/geometric.hpp>

#include "texture_sampling.h"

namespace rt {

namespace {

constexpr double kLeast = 0.01;  // the cosine the bending rules keep above the horizon

std::optional<glm::dvec3> unit(const glm::dvec3& v) {
  const double length = glm::length(v);
  if (!(length > 1e-12) || !std::isfinite(length)) return std::nullopt;
  return v / length;
}

// The interpolated tangent at the hit, in world space, with its bitangent sign.
bool hitTangent(const Scene& scene, const Hit& hit, const SurfaceInteraction& si, glm::dvec3& t,
                double& w) {
  const TriangleMesh& mesh = *si.mesh;
  const double b1 = si.b1, b2 = si.b2, b0 = 1.0 - b1 - b2;
  glm::dvec4 blend;
  if (!mesh.cornerTangents.empty()) {
    const glm::vec4* c = &mesh.cornerTangents[size_t(si.prim) * 3];
    blend = b0 * glm::dvec4(c[0]) + b1 * glm::dvec4(c[1]) + b2 * glm::dvec4(c[2]);
  } else if (!mesh.tangents.empty()) {
    const glm::uvec3 tri = mesh.triangles[si.prim];
    blend = b0 * glm::dvec4(mesh.tangents[tri.x]) + b1 * glm::dvec4(mesh.tangents[tri.y]) +
            b2 * glm::dvec4(mesh.tangents[tri.z]);
  } else {
    return false;
  }
  t = glm::dvec3(blend);
  w = blend.w < 0.0 ? -1.0 : 1.0;
  if (hit.instance != kNoInstance) {
    const AffineTransform placed = scene.instanceTransform(hit.instance);
    t = placed.vectorToWorld(t);
    if (placed.determinant() < 0.0) w = -w;  // a mirror swaps the frame's handedness
  }
  return true;
}

}  // namespace

glm::dvec3 tangentSpaceNormal(const glm::vec3& encoded, float scale, const glm::dvec3& t, double w,
                              const glm::dvec3& n) {
  const glm::dvec3 local = (2.0 * glm::dvec3(encoded) - 1.0) * glm::dvec3(scale, scale, 1.0);
  const auto tangent = unit(t - n * glm::dot(n, t));
  if (!tangent) return n;
  const glm::dvec3 bitangent = w * glm::cross(n, *tangent);
  return unit(local.x * *tangent + local.y * bitangent + local.z * n).value_or(n);
}

glm::dvec3 keepFacing(const glm::dvec3& mapped, const glm::dvec3& interpolated,
                      const glm::dvec3& ng, const glm::dvec3& v) {
  const glm::dvec3 front = glm::dot(ng, v) >= 0.0 ? ng : -ng;  // the side the ray arrives from
  glm::dvec3 n = glm::dot(interpolated, front) >= 0.0 ? mapped : -mapped;
  if (const double below = glm::dot(n, front); below < kLeast)
    n = unit(n + (kLeast - below) * front).value_or(front);
  if (const double behind = glm::dot(n, v); behind < kLeast)
    n = unit(n + (kLeast - behind) * v).value_or(front);
  return n;
}

void applyNormalMap(const Scene& scene, const Hit& hit, const glm::vec3& toViewer,
                    const SurfaceDifferentials* footprint, SurfaceInteraction& si) {
  const Material& m = scene.materials[si.material];
  const TextureRef& ref = m.normalTexture;
  if (!ref.valid() || !si.mesh || size_t(ref.image) >= scene.images.size()) return;
  const int set = ref.texCoord & 1;
  if (si.mesh->texcoords[set].empty()) return;
  glm::dvec3 t;
  double w;
  if (!hitTangent(scene, hit, si, t, w)) return;
  const TextureImage& image = scene.images[size_t(ref.image)];
  const glm::vec4 texel =
      footprint
          ? sampleTexture(image, ref, si.uv[set], {footprint->duvdx[set], footprint->duvdy[set]},
                          scene.render.textureFilter == TextureFiltering::Mipmap)
          : sampleTexture(image, ref, si.uv[set]);
  const glm::dvec3 mapped = tangentSpaceNormal(glm::vec3(texel), m.normalScale, t, w, si.nsExact);
  si.nsExact = keepFacing(mapped, si.nsExact, glm::dvec3(si.ng), glm::dvec3(toViewer));
  si.ns = glm::vec3(si.nsExact);
}

}  // namespace rt
