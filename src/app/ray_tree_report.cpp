#include "ray_tree_report.h"

#include <algorithm>
#include <array>
#include <string>
#include <vector>

#include "camera.h"
#include "eye_light.h"
#include "ray_counters.h"
#include "renderer.h"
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

std::vector<RayRecord> tracePixel(const Scene& scene, const Intersector& intersector, int x, int y,
                                  Color& pixel, CameraShading shading) {
  const PinholeCamera camera(scene.camera, scene.image.width, scene.image.height);
  WhittedIntegrator integrator(scene, intersector);
  std::vector<RayRecord> rays;
  integrator.setRayLog(&rays);
  // The camera hit as the render finds it: its tile's rays in the renderer's order, as one coherent
  // batch (Embree's packet kernel may pick the other surface where two meet at one t). Shadow and
  // secondary rays are traced one at a time here; the render's shadow packets agree with those
  // except, possibly, for a ray through a shared edge.
  const PixelWindow tile{x / kTileSize * kTileSize, y / kTileSize * kTileSize,
                         std::min(x / kTileSize * kTileSize + kTileSize, scene.image.width),
                         std::min(y / kTileSize * kTileSize + kTileSize, scene.image.height)};
  std::array<PixelPosition, size_t(kTileSize) * kTileSize> order;
  const size_t n = cameraRayOrder(tile, order.data());
  std::vector<Ray> batch(n);
  std::vector<Hit> hits(n);
  size_t lane = 0;
  for (size_t i = 0; i < n; ++i) {
    batch[i] = camera.ray(order[i].x + 0.5, order[i].y + 0.5);
    if (order[i].x == x && order[i].y == y) lane = i;
  }
  intersector.intersectCoherent(batch, hits);
  const Ray ray = batch[lane];
  const Hit hit = hits[lane];
  if (shading == CameraShading::EyeLight) {
    pixel = EyeLightShader(scene).radiance(ray, hit);
    rays.push_back(recordRay(scene, RayRecord::Kind::Camera, 0, ray, hit, Color(1.0f)));
    rays.back().contribution = pixel;
    return rays;
  }
  RayCounters counters;
  pixel = integrator.shadeCameraRay(ray, hit, counters);
  return rays;
}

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
