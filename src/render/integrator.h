// Whitted's recursive integrator: direct Phong lighting with shadow rays, plus mirror
// reflection and Snell refraction, cut by depth and by path weight.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "aov.h"
#include "intersector.h"
#include "ray_counters.h"
#include "scene.h"

namespace rt {

// One ray of a pixel's ray tree, for --pixel: recorded in the order the rays are spawned.
struct RayRecord {
  enum class Kind { Camera, Shadow, Reflection, Refraction };
  Kind kind = Kind::Camera;
  int depth = 0;
  glm::vec3 origin{0.0f}, direction{0.0f};
  bool hit = false;         // for shadow rays: blocked by an opaque surface
  uint32_t objectId = 0;    // the surface hit (not for shadow rays)
  float t = 0.0f;
  Color weight{1.0f};       // path weight: the product of k_r, k_t factors down to this ray
  Color contribution{0.0f}; // what this ray adds to the pixel (shadow rays: the light's term)
  uint32_t light = 0;       // shadow rays: which light
  Color transmittance{1.0f};
};

struct IntegratorOptions {
  // Camera hits shaded k_d·|N·D| (a light at the eye, no shadow or secondary rays): the work
  // Embree's own viewer does, for comparing against it.
  bool eyeLight = false;
};

class WhittedIntegrator {
 public:
  WhittedIntegrator(const Scene& scene, const Intersector& intersector, const IntegratorOptions& options = {});

  // Radiance arriving along a camera ray whose closest hit (or miss) is already known.
  Color shadeCameraRay(const Ray& ray, const Hit& hit, RayCounters& counters) const;

  // The same for a batch of neighbouring camera rays: their shadow rays toward each light go to
  // the intersector as one coherent batch per light. The radiance is the same function of the
  // visibilities as shadeCameraRay's; only how the shadow rays are traced differs.
  void shadeCameraBatch(std::span<const Ray> rays, std::span<const Hit> hits, std::span<Color> out,
                        RayCounters& counters) const;

  // The first-hit channels for a camera ray whose closest hit is known.
  PixelAov firstHit(const Ray& ray, const Hit& hit) const;

  // Records every ray traced from here on into `log` (nullptr stops). For one pixel at a time,
  // on one thread: the renderer never sets it.
  void setRayLog(std::vector<RayRecord>* log) { log_ = log; }

 private:
  // What shading needs at a hit, computed once.
  struct ShadingPoint;
  // The shadow ray toward one light and what that light brings when nothing blocks it.
  struct LightSample;
  // A LightSample whose shadow ray shadeCameraBatch has traced.
  struct TracedSample;

  // `direction` is the ray's direction as the integrator carries it, in double (Ray holds its
  // rounding to float for the intersector): refraction bends the double one.
  void shadingPoint(const Ray& ray, const glm::dvec3& direction, const Hit& hit, ShadingPoint& p) const;
  // False when the light cannot contribute at this point (behind it, out of range, or the
  // surface takes no light): then no shadow ray is traced.
  bool lightSample(const ShadingPoint& p, size_t lightIndex, LightSample& s) const;
  Color shade(const Ray& ray, const glm::dvec3& direction, const Hit& hit, int depth, const Color& pathWeight,
              RayCounters& counters) const;
  // `traced`, when given, holds each light's sample with its shadow ray already traced
  // (shadeCameraBatch); otherwise shadow rays are traced here, one at a time.
  Color shadeAt(const ShadingPoint& p, int depth, const Color& pathWeight, RayCounters& counters,
                const TracedSample* traced) const;
  Color eyeLight(const Ray& ray, const Hit& hit) const;
  // Radiance along a secondary ray of the given kind and depth.
  Color follow(RayRecord::Kind kind, const Ray& ray, const glm::dvec3& direction, int depth, const Color& pathWeight,
               RayCounters& counters) const;
  glm::vec3 spawnOrigin(const glm::vec3& p, const glm::vec3& pError, const glm::vec3& n, const glm::vec3& w) const;
  size_t logRay(RayRecord::Kind kind, int depth, const Ray& ray, const Hit& hit, const Color& weight) const;

  const Scene& scene_;
  const Intersector& intersector_;
  IntegratorOptions options_;
  std::vector<RayRecord>* log_ = nullptr;
};

}  // namespace rt
