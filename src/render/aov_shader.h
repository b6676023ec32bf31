// The first-hit channels (--aov) of a camera ray: depth, the shading normal facing the camera,
// the albedo after the checker and textures, and the object's id.
#pragma once

#include "aov.h"
#include "ray.h"
#include "scene.h"

namespace rt {

class AovShader {
 public:
  explicit AovShader(const Scene& scene) : scene_(scene) {}

  // The channels of a camera ray whose closest hit is known; a miss gives PixelAov's defaults.
  PixelAov shade(const Ray& ray, const Hit& hit) const;

 private:
  const Scene& scene_;
};

}  // namespace rt
