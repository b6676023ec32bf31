// Whitted's recursive integrator: direct Phong lighting with shadow rays, plus mirror
// reflection and Snell refraction, cut by depth and by path weight (scene.render).
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "camera.h"
#include "camera_shader.h"
#include "intersector.h"
#include "ray_counters.h"
#include "ray_differential.h"
#include "refraction.h"
#include "scene.h"

namespace rt {

// One ray of a pixel's ray tree, for --pixel: recorded in the order the rays are spawned.
struct RayRecord {
  enum class Kind { Camera, Shadow, Reflection, Refraction };
  Kind kind = Kind::Camera;
  int depth = 0;
  glm::vec3 origin{0.0f}, direction{0.0f};
  bool hit = false;       // for shadow rays: blocked by an opaque surface
  uint32_t objectId = 0;  // the surface hit (not for shadow rays)
  float t = 0.0f;
  Color weight{1.0f};        // path weight: the product of k_r, k_t factors down to this ray
  Color contribution{0.0f};  // what this ray adds to the pixel (shadow rays: the light's term)
  uint32_t light = 0;        // shadow rays: which light
  Color transmittance{1.0f};
  // A reflection or refraction ray not traced: its parent's remainder of the ray budget
  // (`budgetLeft` rays, ray_budget.h) could not pay for it. Origin, direction and hit are unset.
  bool cutByBudget = false;
  uint64_t budgetLeft = 0;
};

// The record of a camera, reflection or refraction ray and what it hit (contribution left 0).
RayRecord recordRay(const Scene& scene, RayRecord::Kind kind, int depth, const Ray& ray,
                    const Hit& hit, const Color& weight);

// What one camera ray may cost in rays: render.ray_budget, raised to 1 + the number of lights so
// that the camera ray and its shadow rays are always traced (ray_budget.h).
uint64_t cameraRayShare(const Scene& scene);

struct LightSample;        // light_sample.h
struct DirectSampleBlock;  // direct_light_lanes.h

class WhittedIntegrator final : public CameraShader {
 public:
  WhittedIntegrator(const Scene& scene, const Intersector& intersector);

  // A batch of neighbouring camera rays: their shadow rays toward each light go to the
  // intersector as one coherent batch per light (one at a time while a ray log is set).
  void shadeCameraRays(std::span<const Ray> rays, std::span<const Hit> hits, std::span<Color> out,
                       RayCounters& counters) const override;
  Color shadeCameraRay(const Ray& ray, const Hit& hit, RayCounters& counters) const override;

  // The batch path holds at most this many reflected and refracted rays waiting for one depth's
  // batch; a hit whose children would pass it traces them depth first at once (the same bits).
  static constexpr size_t kMaxWaitingRays = 4096;

  // Records every ray traced from here on into `log` (nullptr stops). For one pixel at a time,
  // on one thread: the renderer never sets it.
  void setRayLog(std::vector<RayRecord>* log) { log_ = log; }

 private:
  // What shading needs at a hit, computed once.
  struct ShadingPoint;

  // `direction` is the ray's direction as the integrator carries it, in double (Ray holds its
  // rounding to float for the intersector): refraction bends the double one. `differential`: a
  // secondary ray's, when the scene filters textures or checkers (else nullptr). A camera ray's
  // (`cameraRay`; `differential` unused) is made here, only for a hit whose material needs one.
  // `interactionSet`: p.si already holds the hit's surface interaction (sphereInteractions).
  void shadingPoint(const Ray& ray, const glm::dvec3& direction, const Hit& hit,
                    const RayDifferential* differential, bool cameraRay, ShadingPoint& p,
                    bool interactionSet = false) const;
  // shadingPoint in two parts around the hit's footprint, for the batch path to find the
  // footprints of several hits at once: the first returns whether the hit needs one (then
  // p.rayDifferential is set, and surfaceDifferentials with needsCurvature(*p.m) fills
  // p.surfaceDifferentials, which p.footprint must then point to before the second part).
  bool shadingPointStart(const Ray& ray, const glm::dvec3& direction, const Hit& hit,
                         const RayDifferential* differential, bool cameraRay, ShadingPoint& p,
                         bool interactionSet) const;
  void shadingPointFinish(const Hit& hit, ShadingPoint& p) const;
  // Whether a hit on m needs its normal's change: for a mirror's or a refraction's child.
  static bool needsCurvature(const Material& m);
  // False when the light cannot contribute at this point (behind it, out of range, or the
  // surface takes no light): then no shadow ray is traced.
  bool lightSample(const ShadingPoint& p, size_t lightIndex, LightSample& s) const;
  // Every light's sample at p, each shadow ray traced alone, into `samples` (one per light).
  void traceLightSamples(const ShadingPoint& p, LightSample* samples) const;
  // The radiance at p given every light's traced sample; spawns the reflected and refracted rays.
  // It reads `samples` before it spawns anything, so a child may reuse the same storage.
  // `share` is this ray's share of its camera ray's ray budget (ray_budget.h): at least the cost
  // of the ray and its shadow rays.
  Color shadeAt(const ShadingPoint& p, const LightSample* samples, int depth,
                const Color& pathWeight, uint64_t share, RayCounters& counters) const;
  // What p takes from the emission, the ambient term and the lights; adds the shadow rays traced
  // to `spent`, the rays this ray costs its share of the budget.
  Color directLight(const ShadingPoint& p, const LightSample* samples, int depth,
                    const Color& pathWeight, uint64_t& spent, RayCounters& counters) const;
  // The radiance leaving a hit back along the ray: its shading point, its lights, then shadeAt.
  // Depth 0 is a camera ray's hit: `differential` is then unused (shadingPoint).
  Color shadeHit(const Ray& ray, const glm::dvec3& direction, const Hit& hit,
                 const RayDifferential* differential, int depth, const Color& pathWeight,
                 uint64_t share, RayCounters& counters) const;
  // --pixel's record of a camera or secondary ray; its index in the log. Out of line, off the hot
  // path.
  [[gnu::noinline]] size_t logRay(RayRecord::Kind kind, int depth, const Ray& ray, const Hit& hit,
                                  const Color& weight) const;
  // Radiance along a secondary ray of the given kind and depth.
  Color follow(RayRecord::Kind kind, const Ray& ray, const glm::dvec3& direction,
               const RayDifferential* differential, int depth, const Color& pathWeight,
               uint64_t share, RayCounters& counters) const;
  // A reflected or refracted ray of a hit that passed the depth and weight cuts
  // (integrator_parts.h).
  struct ChildRay;
  // p's children into out[0, 2), the reflected one first; their count. Counts the depth and weight
  // cuts; a child the ray budget cannot pay for from this ray's `remainder` comes with share 0
  // (ray_budget.h), for the caller to count, since only it knows the order children are traced in.
  size_t childRays(const ShadingPoint& p, int depth, const Color& pathWeight, uint64_t remainder,
                   RayCounters& counters, ChildRay* out) const;
  // Child c (share > 0) traced on its own, depth first: what it adds to its parent's radiance (its
  // k_r or k_t times what arrives along it). Counts it.
  Color followChild(const ChildRay& c, int depth, RayCounters& counters) const;
  // The batch path of shadeCameraRays: the camera hits, then every depth of reflected and
  // refracted rays, each as one batch (a wavefront), their shadow rays as one batch per light.
  // The same arithmetic as the depth-first path, so the same bits (integrator_wavefront.cpp).
  void shadeWavefront(std::span<const Ray> rays, std::span<const Hit> hits, std::span<Color> out,
                      RayCounters& counters) const;
  // The shading point of every found hit of a batch (rays[i] hit hits[i] at this depth) into
  // points[i]: the surface points and footprints of several hits at once where lanes take them
  // (untransformed spheres, meshes placed by no instance), the others one at a time.
  void shadingPoints(std::span<const ChildRay> rays, std::span<const Hit> hits, int depth,
                     std::span<ShadingPoint> points) const;
  // Every light's sample at points[i] for the hits of a batch, the shadow rays toward each light
  // traced as one batch (a coherent one: the camera hits'): lane i % 8 of
  // samples[i / 8 * lights + light], eight hits to a block (samples: one block per eight hits and
  // light; a lane without a traced sample is left zero).
  void traceLightBatches(std::span<const Hit> hits, std::span<const ShadingPoint> points,
                         std::span<DirectSampleBlock> samples, bool coherent) const;
  // directLight's radiance at every found hit of a batch, given its traced samples (as
  // traceLightBatches lays them out), eight points at a time (direct_light_lanes.h): into
  // radiance[i], and the number of shadow rays traced for the hit into traced[i].
  void directLightBatch(std::span<const Hit> hits, std::span<const ShadingPoint> points,
                        std::span<const DirectSampleBlock> samples, std::span<Color> radiance,
                        std::span<uint32_t> traced) const;
  // --pixel's record of a child the ray budget cut.
  [[gnu::noinline]] void logBudgetCut(RayRecord::Kind kind, int depth, const Color& weight,
                                      uint64_t budgetLeft) const;

  const Scene& scene_;
  const Intersector& intersector_;
  std::vector<RayRecord>* log_ = nullptr;
  // Set when some material's look depends on a hit's footprint (a checker or a texture) and
  // filtering is on: camera rays then carry differentials, spaced as the image's samples are.
  std::optional<PinholeCamera> footprintCamera_;
  std::vector<uint8_t> footprintNeeded_;  // with footprintCamera_: per material, does a hit need it
  double sampleSpacing_ = 1.0;
};

}  // namespace rt
