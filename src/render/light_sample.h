// One light seen from one shading point: the shadow ray toward it and what it brings when nothing
// blocks it. The scalar rule; light_sample_lanes.h runs the same float operations on eight points.
#pragma once

#include <variant>

#include <glm/geometric.hpp>

#include "attenuation.h"
#include "ray.h"
#include "scene.h"
#include "spawn_ray.h"
#include "surface_interaction.h"

namespace rt {

// The shadow ray toward one light, what that light brings when nothing blocks it, and (once
// traced) the fraction that passes.
struct LightSample {
  Ray shadowRay;
  glm::vec3 toLight;
  Color intensity;
  float attenuation = 1.0f;
  bool valid = false;      // the light can contribute here: its shadow ray is traced
  Color visibility{0.0f};  // the shadow ray's transmittance, once traced
};

// A point light, or a spot light's point and cone; both null for a directional light.
struct PointOrSpot {
  const PointLight* point;
  const SpotLight* spot;
};
inline PointOrSpot pointOrSpot(const Light& light) {
  const auto* spot = std::get_if<SpotLight>(&light);
  return {spot ? &spot->point : std::get_if<PointLight>(&light), spot};
}

// The attenuation of a point light (spot: its cone too) at `distance` along the unit `toLight`.
inline float pointLightAttenuation(const PointLight& point, const SpotLight* spot, float distance,
                                   const glm::vec3& toLight) {
  float attenuation = point.clampNear
                          ? shade::lightAttenuation(point.attenuation, distance)
                          : shade::lightAttenuationUnclamped(point.attenuation, distance);
  if (point.range > 0.0f) attenuation *= shade::rangeWindow(distance, point.range);
  if (spot)
    attenuation *=
        shade::spotFalloff(glm::dot(spot->direction, -toLight), spot->cosInner, spot->cosOuter);
  return attenuation;
}

// Sets every member but valid and visibility; false when the light cannot contribute at the
// surface point si with shading normal ns (facing the viewer): behind it, at the point itself, or
// attenuated to nothing. Then no shadow ray is traced.
inline bool sampleLight(const Light& light, const SurfaceInteraction& si, const glm::vec3& ns,
                        const WhittedSettings& settings, LightSample& s) {
  const auto [point, spot] = pointOrSpot(light);
  if (point) {
    const glm::vec3 offset = point->position - si.p;
    const float distance = glm::length(offset);
    if (distance == 0.0f) return false;
    s.toLight = offset / distance;
    if (glm::dot(ns, s.toLight) <= 0.0f) return false;  // both terms vanish: no shadow ray needed
    s.attenuation = pointLightAttenuation(*point, spot, distance, s.toLight);
    if (s.attenuation == 0.0f) return false;
    // the light sits at t = 1
    s.shadowRay = spawnRayTo(si, s.toLight, point->position, settings);
    s.intensity = point->intensity;
    return true;
  }
  const auto& directional = std::get<DirectionalLight>(light);
  s.toLight = -directional.direction;
  if (glm::dot(ns, s.toLight) <= 0.0f) return false;
  s.shadowRay = spawnRay(si, s.toLight, settings);
  s.intensity = directional.intensity;
  s.attenuation = 1.0f;  // directional light is not attenuated
  return true;
}

}  // namespace rt
