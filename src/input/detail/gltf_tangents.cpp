#include "gltf_tangents.h"

#include <cmath>
#include <span>
#include <vector>

#include <glm/geometric.hpp>

#include "tangent_space.h"

namespace rt::gltf {

namespace {

// TANGENT carried into the mesh's space: xyz as a vector (then unit), w's sign swapped by a
// mirroring transform; false when a tangent is zero or non-finite.
bool placedTangents(const std::vector<double>& v, const AffineTransform& transform,
                    std::vector<glm::vec4>& out) {
  const double handedness = transform.determinant() < 0.0 ? -1.0 : 1.0;
  out.reserve(v.size() / 4);
  for (size_t i = 0; i + 3 < v.size(); i += 4) {
    const glm::dvec3 t = transform.vectorToWorld(glm::dvec3(v[i], v[i + 1], v[i + 2]));
    const double length = glm::length(t);
    if (!(length > 0.0) || !std::isfinite(length) || !std::isfinite(v[i + 3])) return false;
    out.emplace_back(glm::vec3(t / length), float(v[i + 3] < 0.0 ? -handedness : handedness));
  }
  return true;
}

// Per-corner tangents of a mesh without normals: each triangle its own flat group, so the mesh is
// unwelded and every corner takes its face's normal.
std::vector<glm::vec4> flatTangents(const TriangleMesh& mesh, const std::vector<glm::vec2>& uvs) {
  std::vector<glm::vec3> positions, normals;
  std::vector<glm::vec2> corners;
  std::vector<glm::uvec3> triangles;
  positions.reserve(mesh.triangles.size() * 3);
  normals.reserve(mesh.triangles.size() * 3);
  corners.reserve(mesh.triangles.size() * 3);
  triangles.reserve(mesh.triangles.size());
  for (const glm::uvec3& t : mesh.triangles) {
    const glm::vec3 p0 = mesh.positions[t.x], p1 = mesh.positions[t.y], p2 = mesh.positions[t.z];
    const glm::vec3 n = glm::normalize(glm::cross(p1 - p0, p2 - p0));
    const auto first = uint32_t(positions.size());
    for (const uint32_t v : {t.x, t.y, t.z}) {
      positions.push_back(mesh.positions[v]);
      normals.push_back(n);
      corners.push_back(uvs[v]);
    }
    triangles.emplace_back(first, first + 1, first + 2);
  }
  return generateTangents(positions, normals, corners, triangles);
}

}  // namespace

void addTangents(const Context& c, const Geometry& g, const AffineTransform& transform,
                 const Material& material, const std::string& path, TriangleMesh& mesh) {
  if (!material.normalTexture.valid()) return;
  const std::vector<glm::vec2>& uvs = mesh.texcoords[material.normalTexture.texCoord & 1];
  if (uvs.empty()) {
    c.warn(path + ": a normal texture without TEXCOORD_" +
           std::to_string(material.normalTexture.texCoord & 1) + "; not mapped");
    return;
  }
  if (g.tangents) {
    if (placedTangents(*g.tangents, transform, mesh.tangents)) return;
    mesh.tangents.clear();
    c.warn(path + ".attributes.TANGENT: non-finite or zero tangents; generated instead");
  }
  mesh.cornerTangents =
      mesh.normals.empty()
          ? flatTangents(mesh, uvs)
          : generateTangents(std::span(mesh.positions.data(), mesh.positions.size()), mesh.normals,
                             uvs, mesh.triangles);
}

}  // namespace rt::gltf
