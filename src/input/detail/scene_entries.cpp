#include "scene_entries.h"

#include <cmath>
#include <numbers>

#include "image_decoder.h"
#include "model_files.h"
#include "scene_keys.h"
#include "scene_values.h"

namespace rt {

using namespace scene_values;

namespace {

inline constexpr EnumName<TexelFilter> kTexelFilterNames[] = {{"linear", TexelFilter::Linear},
                                                              {"nearest", TexelFilter::Nearest}};

// The image `file` names, read through the scene's files and decoded as sRGB colour (charged to
// the scene's texel budget by decodeImage): its index in images.images.
int32_t imageOf(const JsonValue& file, MaterialImages& images) {
  const std::string given = file.asString();
  if (given.empty()) file.fail("must name an image file, got \"\"");
  const std::filesystem::path path = referencedFile(file, images.sceneDir);
  if (const auto it = images.byName.find(given); it != images.byName.end()) return it->second;
  const ReadResult read = images.files.read(images.sceneDir, given);
  if (!read.bytes) refuseFile(file, path, read.failure, read.reason);
  std::string error;
  std::optional<TextureImage> image = decodeImage(*read.bytes, given, true, error);
  if (!image) file.fail(printable(path.string()) + ": cannot decode: " + error);
  const auto index = int32_t(images.images.size());
  images.images.push_back(std::move(*image));
  images.byName.emplace(given, index);
  return index;
}

// "texture": an image multiplying k_d and k_r, on the shape's texture coordinates (shape_uv.h)
// divided by "scale", repeated; "filter" picks the texels within a level and across levels.
TextureRef readTexture(const JsonValue& texture, MaterialImages& images) {
  texture.allowKeys(scene_keys::kTexture);
  TextureRef ref;
  const float scale = positive(texture, "scale", 1.0f);
  const float inverse = 1.0f / scale;
  if (!std::isfinite(inverse)) texture.required("scale").fail("is too small (1 / scale overflows)");
  ref.uvTransform = glm::mat3(inverse, 0.0f, 0.0f, 0.0f, inverse, 0.0f, 0.0f, 0.0f, 1.0f);
  if (const auto filter = texture.find("filter")) {
    const TexelFilter f = named(*filter, kTexelFilterNames);
    ref.magFilter = ref.minFilter = f;
    ref.mipFilter = f == TexelFilter::Linear ? MipFilter::Linear : MipFilter::Nearest;
  }
  ref.image = imageOf(texture.required("file"), images);
  return ref;
}

}  // namespace

Material readMaterial(const JsonValue& entry, MaterialImages& images) {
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
  if (const auto texture = entry.find("texture")) m.diffuseTexture = readTexture(*texture, images);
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
