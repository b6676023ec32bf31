#include "integrator.h"

#include <cmath>

#include <glm/geometric.hpp>

#include "attenuation.h"
#include "float_error.h"
#include "fresnel.h"
#include "phong.h"
#include "refraction.h"
#include "surface_interaction.h"

namespace rt {

namespace {

Color diffuseAt(const Material& m, const glm::vec3& pattern, bool planar) {
  if (!m.checker) return m.diffuse;
  // Parity of each cell index in double, so no cell index overflows an integer.
  const double s = m.checker->size;
  const auto odd = [s](float coordinate) {
    const double cell = std::floor(double(coordinate) / s);
    return std::isfinite(cell) && std::fmod(std::abs(cell), 2.0) == 1.0;
  };
  const bool flip = (odd(pattern.x) != odd(pattern.y)) != (!planar && odd(pattern.z));
  return flip ? m.checker->color : m.diffuse;
}

bool belowInEveryChannel(const Color& c, float threshold) {
  return c.x < threshold && c.y < threshold && c.z < threshold;
}

bool isBlack(const Color& c) { return c.x == 0.0f && c.y == 0.0f && c.z == 0.0f; }

}  // namespace

WhittedIntegrator::WhittedIntegrator(const Scene& scene, const Intersector& intersector)
    : scene_(scene), intersector_(intersector) {}

Color WhittedIntegrator::shadeCameraRay(const Ray& ray, const Hit& hit, RayCounters& counters) const {
  ++counters.camera;
  if (!hit.found()) return scene_.render.background;
  return shade(ray, hit, 0, Color(1.0f), counters);
}

Color WhittedIntegrator::trace(const Ray& ray, int depth, const Color& pathWeight, RayCounters& counters) const {
  Hit hit;
  if (!intersector_.intersect(ray, hit)) return scene_.render.background;
  return shade(ray, hit, depth, pathWeight, counters);
}

Color WhittedIntegrator::shade(const Ray& ray, const Hit& hit, int depth, const Color& pathWeight,
                               RayCounters& counters) const {
  const RenderSettings& settings = scene_.render;
  const SurfaceInteraction si = surfaceInteraction(scene_, ray, hit);
  const Material& m = scene_.materials[si.material];
  const glm::vec3 d = glm::normalize(ray.direction);
  const glm::vec3 toViewer = -d;
  // Two-sided shading: the shading normal faces the incoming ray.
  const glm::vec3 ns = glm::dot(si.ns, toViewer) < 0.0f ? -si.ns : si.ns;

  const Color kd = diffuseAt(m, si.pattern, hit.kind == ShapeKind::Plane);
  Color radiance = m.emission + m.ambient.value_or(kd) * settings.ambient;

  for (const Light& light : scene_.lights) {
    glm::vec3 toLight;
    Ray shadowRay;
    Color intensity;
    float attenuation = 1.0f;
    if (const auto* point = std::get_if<PointLight>(&light)) {
      const glm::vec3 offset = point->position - si.p;
      const float distance = glm::length(offset);
      if (distance == 0.0f) continue;
      toLight = offset / distance;
      if (glm::dot(ns, toLight) <= 0.0f) continue;  // both terms vanish: no shadow ray needed
      shadowRay.origin = offsetRayOrigin(si.p, si.pError, si.ng, toLight);
      shadowRay.direction = point->position - shadowRay.origin;
      shadowRay.tMax = 1.0f;  // the light sits at t = 1
      intensity = point->intensity;
      attenuation = shade::lightAttenuation(point->attenuation, distance);
    } else {
      const auto& directional = std::get<DirectionalLight>(light);
      toLight = -directional.direction;
      if (glm::dot(ns, toLight) <= 0.0f) continue;
      shadowRay.origin = offsetRayOrigin(si.p, si.pError, si.ng, toLight);
      shadowRay.direction = toLight;
      intensity = directional.intensity;
    }
    ++counters.shadow;
    const Color visibility = intersector_.transmittance(shadowRay);
    if (isBlack(visibility)) continue;
    const float specular = settings.specularModel == SpecularModel::Phong
                               ? shade::phongSpecular(ns, toLight, toViewer, m.shininess)
                               : shade::blinnSpecular(ns, toLight, toViewer, m.shininess);
    radiance += visibility * attenuation * intensity * (kd * shade::lambert(ns, toLight) + m.specular * specular);
  }

  // Secondary rays. The refraction side comes from the geometric normal (outward), entering
  // from air when the ray meets the outside. Without Fresnel R is 0, or 1 under total internal
  // reflection: Whitted's constant k_r, k_t.
  std::optional<glm::vec3> refracted;
  float reflectance = 0.0f;  // R: the share of k_t that goes to the reflected ray
  if (m.translucent()) {
    const bool entering = glm::dot(si.ng, d) < 0.0f;
    const glm::vec3 n = entering ? si.ng : -si.ng;
    const float etaI = entering ? 1.0f : m.ior, etaT = entering ? m.ior : 1.0f;
    refracted = shade::refract(d, n, etaI / etaT);
    reflectance = refracted ? shade::fresnelReflectance(m.fresnel, -glm::dot(d, n), etaI, etaT) : 1.0f;
  }
  const auto weights = shade::fresnelWeights(m.reflect, m.transmit, reflectance);

  auto spawn = [&](const glm::vec3& direction, const Color& weight, uint64_t& kindCounter) {
    if (isBlack(weight)) return;
    if (depth + 1 > settings.maxDepth) {
      ++counters.cutByDepth;
      return;
    }
    const Color childWeight = pathWeight * weight;
    if (belowInEveryChannel(childWeight, settings.minWeight)) {
      ++counters.cutByWeight;
      return;
    }
    ++kindCounter;
    const Ray child{offsetRayOrigin(si.p, si.pError, si.ng, direction), direction};
    radiance += weight * trace(child, depth + 1, childWeight, counters);
  };
  spawn(shade::reflect(d, ns), weights.reflect, counters.reflection);
  if (refracted) spawn(*refracted, weights.transmit, counters.refraction);
  return radiance;
}

}  // namespace rt
