// glTF punctual lights and cameras as the Scene's, and the default framing without a placed
// camera.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "gltf_context.h"
#include "scene.h"

namespace rt::gltf {

// The placement whose camera the scene uses: the one `choice` names (a name, or an index as a
// string) when given, else the first placed; none when no node places a camera.
const Placement* placedCamera(const Context& c, const std::vector<Placement>& placements,
                              const std::optional<std::string>& choice);

// Scene::lights from the placed nodes' KHR_lights_punctual lights.
void addLights(const Context& c, const std::vector<Placement>& placements, Scene& scene);

// The camera and image size: from the placed camera's node, else a default framing of the
// built meshes and instances.
void setUpCamera(const Context& c, const Placement* camera, Scene& scene);

}  // namespace rt::gltf
