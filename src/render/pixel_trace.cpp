#include "pixel_trace.h"

#include <algorithm>
#include <array>

#include "camera.h"
#include "eye_light.h"
#include "ray_counters.h"
#include "renderer.h"

namespace rt {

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

}  // namespace rt
