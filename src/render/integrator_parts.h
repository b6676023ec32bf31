// The Whitted integrator's working records, shared by its depth-first path (integrator.cpp) and
// its wavefront path (integrator_wavefront.cpp). Private to those two files.
#pragma once

#include <glm/geometric.hpp>

#include "direct_light.h"
#include "integrator.h"
#include "light_sample.h"
#include "normal_mapping.h"
#include "surface_interaction.h"
#include "surface_material.h"

namespace rt {

// What shading needs at a hit, computed once.
struct WhittedIntegrator::ShadingPoint {
  SurfaceInteraction si;
  const Material* m;
  glm::vec3 d, toViewer, ns;
  glm::dvec3 direction;  // the ray's direction in double (not normalised)
  glm::dvec3 nsExact;    // ns in double, turned the same way
  SurfaceMaterial sm;
  size_t lightCount;
  // With footprints: the ray's differential and the hit's (footprint points to it), else nullptr.
  RayDifferential rayDifferential;
  SurfaceDifferentials surfaceDifferentials;
  const SurfaceDifferentials* footprint;
};

struct WhittedIntegrator::ChildRay {
  RayRecord::Kind kind;  // Reflection or Refraction
  Ray ray;               // set when share > 0
  glm::dvec3 direction;  // the ray's direction in double, as the integrator carries it
  Color weight;          // k_r or k_t (with Fresnel): what the child's radiance is multiplied by
  Color pathWeight;      // the parent's path weight times `weight`
  uint64_t share;        // of the ray budget; 0: the budget cut it
  bool hasDifferential;  // the scene filters footprints: `differential` is the child's
  RayDifferential differential;
};

// The shading point's two parts around its footprint (integrator.h), here where both paths
// reach them: the batch path inlines them into its per-hit loops.
inline bool WhittedIntegrator::needsCurvature(const Material& m) {
  // the normal's change matters only to a mirror's or a refraction's child
  return !isBlack(m.reflect) || m.translucent() || m.metallicRoughnessTexture.valid();
}

inline bool WhittedIntegrator::shadingPointStart(const Ray& ray, const glm::dvec3& direction,
                                                 const Hit& hit,
                                                 const RayDifferential* differential,
                                                 bool cameraRay, ShadingPoint& p,
                                                 bool interactionSet) const {
  p.direction = direction;
  if (!interactionSet) surfaceInteraction(scene_, ray, hit, p.si);
  p.m = &scene_.materials[p.si.material];
  p.d = glm::normalize(ray.direction);
  p.toViewer = -p.d;
  p.footprint = nullptr;
  if (!(cameraRay ? footprintCamera_.has_value() : differential != nullptr) ||
      !footprintNeeded_[p.si.material])
    return false;
  p.rayDifferential =
      cameraRay ? footprintCamera_->differential(ray, sampleSpacing_) : *differential;
  return true;
}

inline void WhittedIntegrator::shadingPointFinish(const Hit& hit, ShadingPoint& p) const {
  if (p.m->normalTexture.valid()) applyNormalMap(scene_, hit, p.toViewer, p.footprint, p.si);
  // Two-sided shading: the shading normal faces the incoming ray.
  const bool flip = glm::dot(p.si.ns, p.toViewer) < 0.0f;
  p.ns = flip ? -p.si.ns : p.si.ns;
  p.nsExact = flip ? -p.si.nsExact : p.si.nsExact;
  evaluateMaterial(scene_, p.si, hit.kind == ShapeKind::Plane, p.sm, p.footprint);
  // A surface with neither diffuse nor specular reflection (unlit, pure mirror or glass) takes
  // nothing from the lights: no shadow rays for it.
  p.lightCount = isBlack(p.sm.kd) && isBlack(p.sm.ks) ? 0 : scene_.lights.size();
}

}  // namespace rt
