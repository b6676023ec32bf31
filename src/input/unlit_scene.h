// A JSON scene that nothing lights renders as before (the ambient term and the background alone),
// but the user is told so, and how to add a light.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "scene.h"

namespace rt {

// True when the scene has a light, or an object whose material emits (non-zero k_e or an emission
// texture).
bool hasLightSource(const Scene& scene);

// Without a light source, the warning "<file>: no light: ...", which suggests a point light at the
// camera; none otherwise.
std::optional<std::string> unlitSceneWarning(const Scene& scene, const std::filesystem::path& file);

}  // namespace rt
