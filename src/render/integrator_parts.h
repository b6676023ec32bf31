// The Whitted integrator's working records, shared by its depth-first path (integrator.cpp) and
// its wavefront path (integrator_wavefront.cpp). Private to those two files.
#pragma once

#include "integrator.h"
#include "light_sample.h"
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

}  // namespace rt
