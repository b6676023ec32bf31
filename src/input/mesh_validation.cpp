#include "mesh_validation.h"

#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

namespace rt {
namespace {

enum class Defect { None, BadIndex, Unusable, ZeroArea };

bool usable(const glm::vec3& p) {
  for (int i = 0; i < 3; ++i) {
    // The negated comparison also rejects NaN.
    if (!(std::fabs(static_cast<double>(p[i])) <= kMaxCoordinate)) return false;
  }
  return true;
}

// `usableVertex[i]`: usable(mesh.positions[i]), worked out once per vertex rather than once per
// corner (a closed mesh's vertex is a corner of about six triangles).
Defect classify(const TriangleMesh& mesh, const std::vector<uint8_t>& usableVertex,
                const glm::uvec3& t) {
  const size_t n = mesh.positions.size();
  if (t.x >= n || t.y >= n || t.z >= n) return Defect::BadIndex;
  if (!usableVertex[t.x] || !usableVertex[t.y] || !usableVertex[t.z]) return Defect::Unusable;
  const glm::vec3& a = mesh.positions[t.x];
  const glm::vec3& b = mesh.positions[t.y];
  const glm::vec3& c = mesh.positions[t.z];
  const glm::dvec3 e1 = glm::dvec3(b) - glm::dvec3(a);
  const glm::dvec3 e2 = glm::dvec3(c) - glm::dvec3(a);
  const glm::dvec3 cross(e1.y * e2.z - e1.z * e2.y, e1.z * e2.x - e1.x * e2.z,
                         e1.x * e2.y - e1.y * e2.x);
  if (cross.x == 0.0 && cross.y == 0.0 && cross.z == 0.0) return Defect::ZeroArea;
  return Defect::None;
}

void appendCount(std::string& text, size_t count, const char* reason) {
  if (count == 0) return;
  if (!text.empty()) text += ", ";
  text += std::to_string(count) + " " + reason;
}

}  // namespace

void removeInvalidTriangles(TriangleMesh& mesh, std::vector<std::string>& warnings) {
  size_t badIndex = 0, unusable = 0, zeroArea = 0;
  size_t kept = 0;
  std::vector<uint8_t> usableVertex(mesh.positions.size());
  for (size_t i = 0; i < mesh.positions.size(); ++i) usableVertex[i] = usable(mesh.positions[i]);
  for (const glm::uvec3& t : mesh.triangles) {
    switch (classify(mesh, usableVertex, t)) {
      case Defect::None: mesh.triangles[kept++] = t; break;
      case Defect::BadIndex: ++badIndex; break;
      case Defect::Unusable: ++unusable; break;
      case Defect::ZeroArea: ++zeroArea; break;
    }
  }
  const size_t total = mesh.triangles.size();
  if (kept == total) return;
  mesh.triangles.resize(kept);

  std::string reasons;
  appendCount(reasons, zeroArea, "zero-area");
  appendCount(reasons, unusable, "non-finite or beyond 1.8e18");
  appendCount(reasons, badIndex, "index out of range");
  warnings.push_back("mesh \"" + mesh.name + "\": dropped " + std::to_string(total - kept) +
                     " of " + std::to_string(total) + " triangles (" + reasons + ")");
}

}  // namespace rt
