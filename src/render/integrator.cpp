#include "integrator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include <glm/geometric.hpp>

#include "direct_light.h"
#include "fresnel.h"
#include "integrator_parts.h"
#include "interior_absorption.h"
#include "normal_mapping.h"
#include "phong.h"
#include "ray_budget.h"
#include "refraction.h"
#include "spawn_ray.h"

namespace rt {

namespace {

bool belowInEveryChannel(const Color& c, float threshold) {
  return c.x < threshold && c.y < threshold && c.z < threshold;
}

// The most one ray can cost by itself: the ray and a shadow ray per light (ray_budget.h).
uint64_t rayCost(const Scene& scene) { return 1 + uint64_t(scene.lights.size()); }

}  // namespace

uint64_t cameraRayShare(const Scene& scene) {
  return std::max(uint64_t(scene.render.rayBudget), rayCost(scene));
}

RayRecord recordRay(const Scene& scene, RayRecord::Kind kind, int depth, const Ray& ray,
                    const Hit& hit, const Color& weight) {
  RayRecord r;
  r.kind = kind;
  r.depth = depth;
  r.origin = ray.origin;
  r.direction = ray.direction;
  r.hit = hit.found();
  r.t = hit.t;
  r.weight = weight;
  if (hit.found()) r.objectId = surfaceInteraction(scene, ray, hit).objectId;
  return r;
}

WhittedIntegrator::WhittedIntegrator(const Scene& scene, const Intersector& intersector)
    : scene_(scene), intersector_(intersector) {
  if (scene.render.textureFilter == TextureFiltering::Off ||
      std::none_of(scene.materials.begin(), scene.materials.end(), filteredMaterial))
    return;
  // A hit's footprint serves its own checker or textures and its children's: a material with
  // neither (no k_r, no k_t, nothing that could give one) needs none.
  footprintNeeded_.reserve(scene.materials.size());
  for (const Material& m : scene.materials)
    footprintNeeded_.push_back(filteredMaterial(m) || !isBlack(m.reflect) || !isBlack(m.transmit) ||
                               m.translucent() || m.metallicRoughnessTexture.valid());
  footprintCamera_.emplace(scene.camera, scene.image.width, scene.image.height);
  // Stratified samples sit 1/√spp of a pixel apart; adaptive ones start at the pixel's corners.
  if (scene.image.aa == Antialiasing::Stratified && scene.image.spp > 1)
    sampleSpacing_ = 1.0 / std::sqrt(double(scene.image.spp));
}

Color WhittedIntegrator::shadeCameraRay(const Ray& ray, const Hit& hit,
                                        RayCounters& counters) const {
  ++counters.camera;
  const size_t slot = log_ ? logRay(RayRecord::Kind::Camera, 0, ray, hit, Color(1.0f)) : 0;
  const Color radiance = hit.found() ? shadeHit(ray, glm::dvec3(ray.direction), hit, nullptr, 0,
                                                Color(1.0f), cameraRayShare(scene_), counters)
                                     : scene_.render.background;
  if (log_) (*log_)[slot].contribution = radiance;
  return radiance;
}

Color WhittedIntegrator::follow(RayRecord::Kind kind, const Ray& ray, const glm::dvec3& direction,
                                const RayDifferential* differential, int depth,
                                const Color& pathWeight, uint64_t share,
                                RayCounters& counters) const {
  Hit hit;
  intersector_.intersect(ray, hit);
  const size_t slot = log_ ? logRay(kind, depth, ray, hit, pathWeight) : 0;
  const Color radiance =
      hit.found() ? shadeHit(ray, direction, hit, differential, depth, pathWeight, share, counters)
                  : scene_.render.background;
  if (log_) (*log_)[slot].contribution = pathWeight * radiance;
  return radiance;
}

size_t WhittedIntegrator::logRay(RayRecord::Kind kind, int depth, const Ray& ray, const Hit& hit,
                                 const Color& weight) const {
  log_->push_back(recordRay(scene_, kind, depth, ray, hit, weight));
  return log_->size() - 1;
}

void WhittedIntegrator::logBudgetCut(RayRecord::Kind kind, int depth, const Color& weight,
                                     uint64_t budgetLeft) const {
  RayRecord r;
  r.kind = kind;
  r.depth = depth;
  r.weight = weight;
  r.cutByBudget = true;
  r.budgetLeft = budgetLeft;
  log_->push_back(r);
}

// Filled in place (a returned ShadingPoint copied into the batch's array stalls on its own stores).
void WhittedIntegrator::shadingPoint(const Ray& ray, const glm::dvec3& direction, const Hit& hit,
                                     const RayDifferential* differential, bool cameraRay,
                                     ShadingPoint& p, bool interactionSet) const {
  if (shadingPointStart(ray, direction, hit, differential, cameraRay, p, interactionSet)) {
    surfaceDifferentials(scene_, hit, p.si, ray.origin, p.d, p.rayDifferential,
                         needsCurvature(*p.m), p.surfaceDifferentials);
    p.footprint = &p.surfaceDifferentials;
  }
  shadingPointFinish(hit, p);
}

bool WhittedIntegrator::lightSample(const ShadingPoint& p, size_t lightIndex,
                                    LightSample& s) const {
  return lightIndex < p.lightCount &&
         sampleLight(scene_.lights[lightIndex], p.si, p.ns, scene_.render, s);
}

void WhittedIntegrator::shadeCameraRays(std::span<const Ray> rays, std::span<const Hit> hits,
                                        std::span<Color> out, RayCounters& counters) const {
  if (log_) {  // --pixel: every ray in spawn order, each shadow ray on its own
    for (size_t i = 0; i < rays.size(); ++i) out[i] = shadeCameraRay(rays[i], hits[i], counters);
    return;
  }
  shadeWavefront(rays, hits, out, counters);
}

void WhittedIntegrator::traceLightSamples(const ShadingPoint& p, LightSample* samples) const {
  for (size_t l = 0; l < p.lightCount; ++l) {
    LightSample& s = samples[l];
    s.valid = lightSample(p, l, s);  // which sets every member shading reads
    if (s.valid) s.visibility = intersector_.transmittance(s.shadowRay);
  }
}

Color WhittedIntegrator::shadeHit(const Ray& ray, const glm::dvec3& direction, const Hit& hit,
                                  const RayDifferential* differential, int depth,
                                  const Color& pathWeight, uint64_t share,
                                  RayCounters& counters) const {
  // One sample per light: on the stack for the usual few lights (a thread_local would cost a
  // __tls_get_addr call per hit in the Python module, a shared object); for more, one
  // thread-local array reused at every depth (shadeAt reads them before it spawns a child).
  constexpr size_t kLightsOnStack = 4;
  std::array<LightSample, kLightsOnStack> onStack;
  LightSample* samples = onStack.data();
  if (scene_.lights.size() > kLightsOnStack) {
    thread_local std::vector<LightSample> many;
    many.resize(scene_.lights.size());
    samples = many.data();
  }
  ShadingPoint p;
  shadingPoint(ray, direction, hit, differential, depth == 0, p);
  traceLightSamples(p, samples);
  const Color radiance = shadeAt(p, samples, depth, pathWeight, share, counters);
  return p.m->absorbs() ? radiance * interiorAbsorption(*p.m, p.si.ng, p.d, ray, hit.t) : radiance;
}

Color WhittedIntegrator::shadeAt(const ShadingPoint& p, const LightSample* samples, int depth,
                                 const Color& pathWeight, uint64_t share,
                                 RayCounters& counters) const {
  uint64_t spent = 1;  // this ray and its shadow rays, from its share of the ray budget
  Color radiance = directLight(p, samples, depth, pathWeight, spent, counters);
  std::array<ChildRay, 2> children;
  const size_t n = childRays(p, depth, pathWeight, share - spent, counters, children.data());
  for (size_t i = 0; i < n; ++i) {
    const ChildRay& c = children[i];
    if (c.share > 0) {
      radiance += followChild(c, depth, counters);
      continue;
    }
    ++counters.cutByBudget;
    if (log_) logBudgetCut(c.kind, depth + 1, c.pathWeight, share - spent);
  }
  return radiance;
}

Color WhittedIntegrator::followChild(const ChildRay& c, int depth, RayCounters& counters) const {
  ++(c.kind == RayRecord::Kind::Reflection ? counters.reflection : counters.refraction);
  return c.weight * follow(c.kind, c.ray, c.direction,
                           c.hasDifferential ? &c.differential : nullptr, depth + 1, c.pathWeight,
                           c.share, counters);
}

Color WhittedIntegrator::directLight(const ShadingPoint& p, const LightSample* samples, int depth,
                                     const Color& pathWeight, uint64_t& spent,
                                     RayCounters& counters) const {
  const WhittedSettings& settings = scene_.render;
  const SurfaceMaterial& sm = p.sm;
  Color radiance = sm.ke + sm.ka * settings.ambient;
  for (size_t lightIndex = 0; lightIndex < p.lightCount; ++lightIndex) {
    const LightSample& s = samples[lightIndex];
    if (!s.valid) continue;
    ++counters.shadow;
    ++spent;
    const Color& visibility = s.visibility;
    Color direct(0.0f);
    if (!isBlack(visibility)) {
      direct = directTerm(p.ns, p.toViewer, sm, s, settings.specularModel);
      radiance += direct;
    }
    if (log_) {
      RayRecord r;
      r.kind = RayRecord::Kind::Shadow;
      r.depth = depth;
      r.origin = s.shadowRay.origin;
      r.direction = s.shadowRay.direction;
      r.hit = isBlack(visibility);
      r.t = s.shadowRay.tMax;
      r.weight = pathWeight;
      r.contribution = pathWeight * direct;
      r.light = uint32_t(lightIndex);
      r.transmittance = visibility;
      log_->push_back(r);
    }
  }
  return radiance;
}

size_t WhittedIntegrator::childRays(const ShadingPoint& p, int depth, const Color& pathWeight,
                                    uint64_t remainder, RayCounters& counters,
                                    ChildRay* out) const {
  // Neither k_r nor k_t: no child, and nothing counted (a black weight is never cut).
  if (isBlack(p.sm.kr) && isBlack(p.sm.kt)) return 0;
  const WhittedSettings& settings = scene_.render;
  const SurfaceInteraction& si = p.si;
  const Material& m = *p.m;
  const glm::vec3& d = p.d;
  // The refraction side comes from the geometric normal (outward), entering from air when the
  // ray meets the outside. Without Fresnel R is 0, or 1 under total internal reflection:
  // Whitted's constant k_r, k_t.
  struct Refraction {
    glm::dvec3 direction;
    float normalSign;  // the normal it bends about, facing the ray, as a sign on si.ns
    float eta;         // η_i / η_t
  };
  std::optional<Refraction> refracted;
  float reflectance = 0.0f;  // R: the share of k_t that goes to the reflected ray
  if (m.translucent() && !isBlack(p.sm.kt)) {
    // The geometric normal decides the side; the shading normal, turned to that side, bends the
    // ray.
    const bool entering = glm::dot(si.ng, d) < 0.0f;
    const bool outwardIsNs = glm::dot(si.ns, si.ng) >= 0.0f;
    const glm::vec3 outward = outwardIsNs ? si.ns : -si.ns;
    const glm::vec3 n = entering ? outward : -outward;
    const glm::dvec3 nExact = outwardIsNs == entering ? si.nsExact : -si.nsExact;
    const float etaI = entering ? 1.0f : m.ior, etaT = entering ? m.ior : 1.0f;
    if (const auto t = shade::refract(p.direction, nExact, double(etaI) / double(etaT)))
      refracted = Refraction{*t, outwardIsNs == entering ? 1.0f : -1.0f, etaI / etaT};
    reflectance =
        refracted ? shade::fresnelReflectance(m.fresnel, -glm::dot(d, n), etaI, etaT) : 1.0f;
  }
  const auto weights = shade::fresnelWeights(p.sm.kr, p.sm.kt, reflectance);

  // Depth and weight cut first; the children left share what this ray leaves of its budget.
  auto wanted = [&](const Color& weight) {
    if (isBlack(weight)) return false;
    if (depth + 1 > settings.maxDepth) {
      ++counters.cutByDepth;
      return false;
    }
    if (belowInEveryChannel(pathWeight * weight, settings.minWeight)) {
      ++counters.cutByWeight;
      return false;
    }
    return true;
  };
  const bool reflects = wanted(weights.reflect);
  const bool refracts = refracted && wanted(weights.transmit);
  if (!reflects && !refracts) return 0;
  const ChildShares shares =
      splitRayBudget(remainder, rayCost(scene_), reflects ? budgetSplitWeight(weights.reflect) : 0,
                     refracts ? budgetSplitWeight(weights.transmit) : 0);
  size_t n = 0;
  // inlined at both uses: a call per child cost more than the two copies
  auto child = [&](RayRecord::Kind kind, const glm::dvec3& exact, const Color& weight,
                   uint64_t share) __attribute__((always_inline)) {
    ChildRay* c = &out[n++];
    c->kind = kind;
    c->direction = exact;
    c->weight = weight;
    c->pathWeight = pathWeight * weight;
    c->share = share;
    c->hasDifferential = share > 0 && p.footprint;
    if (share > 0) c->ray = spawnRay(si, glm::vec3(exact), settings);
    return c;
  };
  if (reflects) {
    ChildRay& c =
        *child(RayRecord::Kind::Reflection, shade::reflect(glm::normalize(p.direction), p.nsExact),
               weights.reflect, shares.reflected);
    if (c.hasDifferential) {
      // p.ns is si.ns turned to face the ray: its derivatives turn with it
      const float sign = glm::dot(p.ns, si.ns) < 0.0f ? -1.0f : 1.0f;
      const SurfaceDifferentials& f = *p.footprint;
      c.differential =
          reflectedDifferential(p.d, p.ns, sign * f.dndx, sign * f.dndy, f, p.rayDifferential);
    }
  }
  if (refracts) {
    ChildRay& c = *child(RayRecord::Kind::Refraction, refracted->direction, weights.transmit,
                         shares.refracted);
    if (c.hasDifferential) {
      const SurfaceDifferentials& f = *p.footprint;
      const float sign = refracted->normalSign;
      c.differential = refractedDifferential(
          p.d, sign * si.ns, sign * f.dndx, sign * f.dndy, refracted->eta,
          glm::normalize(glm::vec3(refracted->direction)), f, p.rayDifferential);
    }
  }
  return n;
}

}  // namespace rt
