#include "unlit_scene.h"

#include <sstream>

namespace rt {

bool hasLightSource(const Scene& scene) {
  if (!scene.lights.empty()) return true;
  const auto emits = [&](uint32_t material) {
    const Material& m = scene.materials[material];
    return m.emission.x > 0.0f || m.emission.y > 0.0f || m.emission.z > 0.0f ||
           m.emissionTexture.valid();
  };
  const auto anyEmits = [&](const auto& shapes) {
    for (const auto& shape : shapes)
      if (emits(shape.material)) return true;
    return false;
  };
  return anyEmits(scene.spheres) || anyEmits(scene.cylinders) || anyEmits(scene.boxes) ||
         anyEmits(scene.planes) || anyEmits(scene.meshes);
}

std::optional<std::string> unlitSceneWarning(const Scene& scene,
                                             const std::filesystem::path& file) {
  if (hasLightSource(scene)) return std::nullopt;
  // The camera's position as the file gives it (before any re-centring).
  const glm::dvec3 eye = glm::dvec3(scene.camera.from) + scene.origin;
  std::ostringstream text;
  text << file.string()
       << ": no light: the scene has no \"lights\" entry and no object with an emissive material,"
          " so only the ambient term and the background show; add a \"lights\" entry such as "
          "{\"type\": \"point\", \"position\": ["
       << eye.x << ", " << eye.y << ", " << eye.z << "]} (a light at the camera)";
  return text.str();
}

}  // namespace rt
