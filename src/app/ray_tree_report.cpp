#include "ray_tree_report.h"

#include <algorithm>
#include <array>
#include <string>
#include <vector>

#include "shape_kinds.h"
#include "terminal_text.h"

namespace rt {

namespace {

const char* kindName(RayRecord::Kind kind) {
  switch (kind) {
    case RayRecord::Kind::Camera: return "camera";
    case RayRecord::Kind::Shadow: return "shadow";
    case RayRecord::Kind::Reflection: return "reflection";
    case RayRecord::Kind::Refraction: return "refraction";
  }
  return "?";
}

// "object 2 (sphere, material glass)": the object by its index in the scene file.
std::string describeObject(const Scene& scene, uint32_t id) {
  const auto found = [&](const char* type, uint32_t material) {
    return "object " + std::to_string(id) + " (" + type + ", material " +
           printable(scene.materialNames[material]) + ")";
  };
  std::string described;
  forEachAnalyticShape([&]<class Shape>(std::type_identity<Shape>) {
    for (const Shape& s : shapesOf<Shape>(scene))
      if (described.empty() && s.objectId == id)
        described = found(ShapeTraits<Shape>::name, s.material);
  });
  if (!described.empty()) return described;
  for (const auto& p : scene.planes)
    if (p.objectId == id) return found("plane", p.material);
  for (const auto& m : scene.meshes)
    if (!m.instanced && m.objectId == id) return found("mesh", m.material);
  for (const auto& i : scene.instances)
    if (i.objectId == id) return found("mesh instance", scene.meshes[i.mesh].material);
  return "object " + std::to_string(id);
}

std::string vec(const glm::vec3& v) {
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "(%.6g, %.6g, %.6g)", v.x, v.y, v.z);
  return buffer;
}

}  // namespace

void printRayTree(std::FILE* out, const Scene& scene, int x, int y,
                  const std::vector<RayRecord>& rays, const Color& pixel) {
  const size_t traced = size_t(
      std::count_if(rays.begin(), rays.end(), [](const RayRecord& r) { return !r.cutByBudget; }));
  std::fprintf(out, "pixel (%d, %d) = %s from %zu rays\n", x, y, vec(pixel).c_str(), traced);
  for (const RayRecord& r : rays) {
    const std::string indent(size_t(2 * r.depth + (r.kind == RayRecord::Kind::Shadow ? 2 : 0)),
                             ' ');
    if (r.cutByBudget) {
      std::fprintf(out,
                   "%s%s depth %d cut by the ray budget: %llu rays left, a ray may cost %zu | "
                   "weight %s\n",
                   indent.c_str(), kindName(r.kind), r.depth, (unsigned long long)r.budgetLeft,
                   scene.lights.size() + 1, vec(r.weight).c_str());
      continue;
    }
    std::string what;
    if (r.kind == RayRecord::Kind::Shadow) {
      what = "to light " + std::to_string(r.light) +
             (r.hit ? ": blocked" : ": transmittance " + vec(r.transmittance));
    } else {
      char t[48];
      std::snprintf(t, sizeof t, " at t = %.6g", r.t);
      what = r.hit ? "hits " + describeObject(scene, r.objectId) + t : "misses: background";
    }
    std::fprintf(out, "%s%s depth %d o %s d %s %s | weight %s | contributes %s\n", indent.c_str(),
                 kindName(r.kind), r.depth, vec(r.origin).c_str(), vec(r.direction).c_str(),
                 what.c_str(), vec(r.weight).c_str(), vec(r.contribution).c_str());
  }
}

}  // namespace rt
