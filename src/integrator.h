// Whitted's recursive integrator: direct Phong lighting with shadow rays, plus mirror
// reflection and Snell refraction, cut by depth and by path weight.
#pragma once

#include "intersector.h"
#include "ray_counters.h"
#include "scene.h"

namespace rt {

class WhittedIntegrator {
 public:
  WhittedIntegrator(const Scene& scene, const Intersector& intersector);

  // Radiance arriving along a camera ray whose closest hit (or miss) is already known.
  Color shadeCameraRay(const Ray& ray, const Hit& hit, RayCounters& counters) const;

  // Radiance along a ray at the given depth (camera rays are depth 0).
  Color trace(const Ray& ray, int depth, const Color& pathWeight, RayCounters& counters) const;

 private:
  Color shade(const Ray& ray, const Hit& hit, int depth, const Color& pathWeight, RayCounters& counters) const;

  const Scene& scene_;
  const Intersector& intersector_;
};

}  // namespace rt
