// --eye-light: camera hits shaded k_d·|N·D| as by a light at the eye, nothing spawned: the work
// Embree's own viewer does, for comparing with it.
#pragma once

#include "camera_shader.h"

namespace rt {

class EyeLightShader final : public CameraShader {
 public:
  explicit EyeLightShader(const Scene& scene) : scene_(scene) {}

  void shadeCameraRays(std::span<const Ray> rays, std::span<const Hit> hits, std::span<Color> out,
                       RayCounters& counters) const override;
  Color shadeCameraRay(const Ray& ray, const Hit& hit, RayCounters& counters) const override {
    ++counters.camera;
    return radiance(ray, hit);
  }

  // The radiance along one camera ray with its hit (background on a miss).
  Color radiance(const Ray& ray, const Hit& hit) const;

 private:
  const Scene& scene_;
};

}  // namespace rt
