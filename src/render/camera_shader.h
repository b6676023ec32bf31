// What the tile renderer does with camera rays whose closest hits are known: the Whitted
// integrator, or the eye-light shader that compares with Embree's viewer.
#pragma once

#include <span>

#include "ray.h"
#include "ray_counters.h"
#include "scene.h"

namespace rt {

// How camera hits are shaded (rt render --eye-light chooses EyeLight).
enum class CameraShading { Whitted, EyeLight };

class CameraShader {
 public:
  virtual ~CameraShader() = default;

  // out[i]: the radiance arriving along rays[i], whose closest hit is hits[i]: a batch of
  // neighbouring rays (a tile's, in cameraRayOrder), whose shadow rays may go as batches too.
  // Counts the camera rays and every ray they spawn.
  virtual void shadeCameraRays(std::span<const Ray> rays, std::span<const Hit> hits,
                               std::span<Color> out, RayCounters& counters) const = 0;

  // The same for one ray alone, every ray it spawns traced on its own (adaptive antialiasing).
  virtual Color shadeCameraRay(const Ray& ray, const Hit& hit, RayCounters& counters) const = 0;
};

}  // namespace rt
