// Colour as the renderer carries it.
#pragma once

#include <glm/vec3.hpp>

namespace rt {

using Color = glm::vec3;  // linear RGB, never clamped before output

}  // namespace rt
