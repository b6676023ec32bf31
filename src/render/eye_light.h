// --eye-light: camera hits shaded k_d·|N·D| as by a light at the eye, nothing spawned: the work
// Embree's own viewer does, for comparing with it.
#pragma once

#include <cstdint>
#include <vector>

#include "camera_shader.h"

namespace rt {

class EyeLightShader final : public CameraShader {
 public:
  explicit EyeLightShader(const Scene& scene);

  void shadeCameraRays(std::span<const Ray> rays, std::span<const Hit> hits, std::span<Color> out,
                       RayCounters& counters) const override;
  Color shadeCameraRay(const Ray& ray, const Hit& hit, RayCounters& counters) const override {
    ++counters.camera;
    return radiance(ray, hit);
  }

  // The radiance along one camera ray with its hit (background on a miss).
  Color radiance(const Ray& ray, const Hit& hit) const;

 private:
  // Whether a hit on a baked triangle with a normal is shaded from that normal alone, by mesh
  // index: its material's k_d is a constant (uniformDiffuse), decided once per mesh, not per hit.
  bool fromHitNormal(const Hit& hit) const;

  const Scene& scene_;
  std::vector<uint8_t> meshFromNormal_;  // by mesh index: uniformDiffuse of the mesh's material
  std::vector<Color> meshDiffuse_;       // by mesh index: its material's k_d
};

}  // namespace rt
