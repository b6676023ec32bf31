#include "scene_entries.h"

#include <cmath>
#include <numbers>

#include "scene_keys.h"
#include "scene_values.h"

namespace rt {

using namespace scene_values;

Material readMaterial(const JsonValue& entry) {
  entry.allowKeys(scene_keys::kMaterial);
  Material m;
  m.diffuse = color(entry, "diffuse", m.diffuse);
  if (const auto ambient = entry.find("ambient")) m.ambient = nonNegativeVec3(*ambient, "colour");
  m.specular = color(entry, "specular", m.specular);
  m.shininess = nonNegative(entry, "shininess", m.shininess);
  m.emission = color(entry, "emission", m.emission);
  m.reflect = color(entry, "reflect", m.reflect);
  m.transmit = color(entry, "transmit", m.transmit);
  m.ior = positive(entry, "ior", m.ior);
  if (const auto fresnel = entry.find("fresnel")) m.fresnel = named(*fresnel, kFresnelModelNames);
  // Beer–Lambert absorption inside (glTF's KHR_materials_volume): absent, none.
  m.attenuationColor = fractionColor(entry, "attenuation_color", m.attenuationColor);
  m.attenuationDistance = positive(entry, "attenuation_distance", m.attenuationDistance);
  if (const auto checkerMember = entry.find("checker")) {
    checkerMember->allowKeys(scene_keys::kChecker);
    Checker checker;
    checker.color = color(*checkerMember, "color", checker.color);
    checker.size = positive(*checkerMember, "size", checker.size);
    m.checker = checker;
  }
  return m;
}

void readLight(const JsonValue& entry, Scene& scene) {
  const glm::dvec3& origin = scene.origin;
  const std::string type = typeOf(entry, scene_keys::kLightTypes, "light");
  if (type == "point")
    entry.allowKeys(scene_keys::kPointLight);
  else if (type == "spot")
    entry.allowKeys(scene_keys::kSpotLight);
  else
    entry.allowKeys(scene_keys::kDirectionalLight);
  const Color lightColor = color(entry, "color", Color(1.0f));
  const float intensity = nonNegative(entry, "intensity", 1.0f);
  const Color power = lightColor * intensity;
  if (!(std::isfinite(power.x) && std::isfinite(power.y) && std::isfinite(power.z)))
    entry.required("intensity").fail("color x intensity overflows the float range");

  if (type == "point" || type == "spot") {
    PointLight light;
    light.position = position(entry.required("position"), origin);
    light.intensity = power;
    if (const auto attenuation = entry.find("attenuation")) {
      light.attenuation = nonNegativeVec3(*attenuation, "attenuation");
      if (light.attenuation == glm::vec3(0.0f))
        attenuation->fail("must not be all zero (the light would be infinitely bright)");
    }
    if (type == "point") {
      scene.lights.emplace_back(light);
      return;
    }
    // Cone half-angles in degrees; the falloff between them is glTF's (attenuation.h).
    SpotLight spot;
    spot.point = light;
    spot.direction = unitVector(entry.required("direction"));
    const float inner = nonNegative(entry, "inner_angle", 0.0f),
                outer = nonNegative(entry, "outer_angle", 45.0f);
    if (!(outer > inner && outer <= 90.0f))
      (entry.find("outer_angle") ? *entry.find("outer_angle") : entry)
          .fail("the cone needs 0 <= inner_angle < outer_angle <= 90 degrees");
    spot.cosInner = float(std::cos(double(inner) * std::numbers::pi / 180.0));
    spot.cosOuter = float(std::cos(double(outer) * std::numbers::pi / 180.0));
    scene.lights.emplace_back(spot);
  } else {
    DirectionalLight light;
    light.direction = unitVector(entry.required("direction"));
    light.intensity = power;
    scene.lights.emplace_back(light);
  }
}

}  // namespace rt
