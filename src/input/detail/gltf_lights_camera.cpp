// glTF lights (KHR_lights_punctual) and cameras converted to the Scene's (the light rule:
// docs/scene-format.md, glTF section); without a camera, the default framing (model_framing.h).
#include "gltf_lights_camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include "camera_frame.h"
#include "gltf_materials.h"
#include "input_error.h"
#include "model_framing.h"

namespace rt::gltf {
namespace {

// The shader's diffuse term lacks Lambert's 1/π: with it here, a white surface under E lux shows
// E/π cd/m².
constexpr float kLightScale = 1.0f / std::numbers::pi_v<float>;

// The camera `choice` names: the first of that name, else the index it spells.
size_t chosenCamera(const Context& c, const std::string& choice) {
  const auto& cameras = c.model.cameras;
  for (size_t i = 0; i < cameras.size(); ++i)
    if (cameras[i].name == choice) return i;
  size_t used = 0;
  const bool numeric = !choice.empty() && std::all_of(choice.begin(), choice.end(), [](char ch) {
    return ch >= '0' && ch <= '9';
  });
  if (numeric && choice.size() < 10) used = std::stoul(choice);
  if (!numeric || used >= cameras.size())
    throw InputError(c.file + ": no camera named or numbered \"" + choice + "\" (" +
                     std::to_string(cameras.size()) + " cameras)");
  return used;
}

// The unit direction a directional or spot light (`kind`) at p shines: the node's −z.
glm::vec3 lightDirection(const Context& c, const Placement& p, const char* kind) {
  const glm::dvec3 d = glm::dmat3(p.world) * glm::dvec3(0, 0, -1);
  const double length = glm::length(d);
  if (!(length > 0.0))
    c.fail(idx("nodes", p.node), std::string("degenerate transform for a ") + kind + " light");
  return glm::vec3(d / length);
}

// Light `li` of the file placed at p.
void addLight(const Context& c, const Placement& p, int li, Scene& scene) {
  const tinygltf::Light& gl = c.model.lights[size_t(li)];
  const double intensity = std::isfinite(gl.intensity) && gl.intensity >= 0.0 ? gl.intensity : 1.0;
  const Color color = colorOr(gl.color, Color(1.0f)) * float(intensity) * kLightScale;
  if (gl.type == "directional") {
    scene.lights.push_back(DirectionalLight{lightDirection(c, p, "directional"), color});
    return;
  }
  const std::string lightPath = "KHR_lights_punctual.lights[" + std::to_string(li) + "]";
  if (gl.type != "point" && gl.type != "spot")
    c.fail(lightPath + ".type", "unknown type \"" + gl.type + "\"");
  PointLight light;
  light.position = glm::vec3(p.world[3]);
  light.intensity = color;
  light.attenuation = {0, 0, 1};  // the inverse square, not clamped near the light
  light.clampNear = false;
  if (!std::isfinite(gl.range) || gl.range < 0.0)
    c.fail(lightPath + ".range", "must be a positive number");
  light.range = float(gl.range);  // 0: tinygltf's "absent"
  if (gl.type == "point") {
    scene.lights.push_back(light);
    return;
  }
  const double inner = gl.spot.innerConeAngle, outer = gl.spot.outerConeAngle;
  if (!(inner >= 0.0 && inner < outer && outer <= std::numbers::pi / 2))
    c.fail(lightPath + ".spot",
           "cone angles must satisfy 0 <= innerConeAngle < outerConeAngle <= π/2");
  SpotLight spot;
  spot.point = light;
  spot.direction = lightDirection(c, p, "spot");
  spot.cosInner = float(std::cos(inner));
  spot.cosOuter = float(std::cos(outer));
  scene.lights.push_back(spot);
}

// The camera of the node placed at p: its position, −z forward and +y up, and its projection
// (the image height from its aspect ratio, 640 wide).
void setUpNodeCamera(const Context& c, const Placement& p, Scene& scene) {
  const auto cameraIndex = size_t(c.model.nodes[p.node].camera);
  const tinygltf::Camera& gc = c.model.cameras[cameraIndex];
  const std::string cp = idx("cameras", cameraIndex);
  const glm::dmat4& w = p.world;
  const glm::dvec3 eye(w[3]);
  glm::dvec3 forward = glm::dmat3(w) * glm::dvec3(0, 0, -1);
  glm::dvec3 up = glm::dmat3(w) * glm::dvec3(0, 1, 0);
  if (!(glm::length(forward) > 0.0) || !(glm::length(up) > 0.0) ||
      !(glm::length(glm::cross(forward, up)) > 0.0))
    c.fail(idx("nodes", p.node), "degenerate transform for a camera");
  forward = glm::normalize(forward);
  scene.camera.from = glm::vec3(eye);
  scene.camera.to = glm::vec3(eye + forward);
  scene.camera.up = glm::vec3(glm::normalize(up));
  if (gc.type == "orthographic") {
    const double xmag = gc.orthographic.xmag, ymag = gc.orthographic.ymag;
    if (!(std::isfinite(xmag) && xmag != 0.0))
      c.fail(cp + ".orthographic.xmag", "must be a non-zero number");
    if (!(std::isfinite(ymag) && ymag != 0.0))
      c.fail(cp + ".orthographic.ymag", "must be a non-zero number");
    scene.camera.projection = Projection::Orthographic;
    scene.camera.orthoHeight = float(2.0 * std::abs(ymag));  // the view spans ±ymag, ±xmag
    scene.image.height = std::clamp(int(std::lround(640.0 * std::abs(ymag / xmag))), 1, 16384);
  } else {
    const double yfov = gc.perspective.yfov;
    if (!(yfov > 0.0 && yfov < std::numbers::pi))
      c.fail(cp + ".perspective.yfov", "must be in (0, π)");
    scene.camera.fovY = float(yfov * 180.0 / std::numbers::pi);
    const double aspect = gc.perspective.aspectRatio;
    if (std::isfinite(aspect) && aspect > 0.0)
      scene.image.height = std::clamp(int(std::lround(640.0 / aspect)), 1, 16384);
  }
  // Every camera ray within the range a backend takes (a far eye, a huge ymag, an up that is
  // the view direction once in single precision).
  if (const auto problem = cameraRayProblem(scene.camera, scene.image.width, scene.image.height))
    c.fail(idx("nodes", p.node), "the camera " + cp + ": " + *problem);
}

}  // namespace

const Placement* placedCamera(const Context& c, const std::vector<Placement>& placements,
                              const std::optional<std::string>& choice) {
  std::optional<size_t> chosen;
  if (choice) chosen = chosenCamera(c, *choice);
  for (const Placement& p : placements) {
    const int ci = c.model.nodes[p.node].camera;
    if (ci < 0) continue;
    if (size_t(ci) >= c.model.cameras.size())
      c.fail(idx("nodes", p.node) + ".camera", "camera " + std::to_string(ci) + " does not exist");
    if (!chosen || size_t(ci) == *chosen) return &p;
  }
  if (chosen)
    throw InputError(c.file + ": " + idx("cameras", *chosen) +
                     ": no node of the scene places this camera");
  return nullptr;
}

void addLights(const Context& c, const std::vector<Placement>& placements, Scene& scene) {
  for (const Placement& p : placements) {
    const tinygltf::Node& node = c.model.nodes[p.node];
    const auto e = node.extensions.find("KHR_lights_punctual");
    if (e == node.extensions.end() || !e->second.IsObject() || !e->second.Has("light")) continue;
    const tinygltf::Value& v = e->second.Get("light");
    const std::string lp = idx("nodes", p.node) + ".extensions.KHR_lights_punctual.light";
    if (!v.IsInt()) c.fail(lp, "must be an integer");
    const int li = v.GetNumberAsInt();
    if (li < 0 || size_t(li) >= c.model.lights.size())
      c.fail(lp, "light " + std::to_string(li) + " does not exist");
    addLight(c, p, li, scene);
  }
}

void setUpCamera(const Context& c, const Placement* camera, Scene& scene) {
  scene.image.width = kModelImageWidth;
  scene.image.height = kModelImageHeight;
  if (camera)
    setUpNodeCamera(c, *camera, scene);
  else
    frameBuiltGeometry(scene, kModelFovYDegrees, c.file);
}

}  // namespace rt::gltf
