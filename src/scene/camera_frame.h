// The camera's frame in the scene: the eye, the unit view direction and the image plane's half
// extents, as the renderer's camera builds its rays from them (render/camera.h), and whether
// every ray it builds lies in the range a backend takes (ray_range.h).
#pragma once

#include <optional>
#include <string>

#include <glm/vec3.hpp>

#include "scene.h"

namespace rt {

struct CameraFrame {
  glm::dvec3 origin;   // `from`
  glm::dvec3 forward;  // unit, from `from` toward `to`
  // Half the image plane's extent: at distance 1 (perspective) or through `from` (orthographic).
  glm::dvec3 right, up;
  bool orthographic = false;
};

// The frame of `camera` for an image of width × height pixels (both > 0). Its numbers may be
// NaN, infinite or beyond the ray range when the camera is not traceable (below).
CameraFrame cameraFrame(const Camera& camera, int width, int height);

// Why some ray of `camera` at width × height would fall outside the ray range (a NaN or infinite
// component, an origin beyond ±kMaxRayComponent), as a sentence naming the cause; nothing when
// every ray is in range. The loaders refuse such a camera, naming it, and the renderer's camera
// refuses it too (a command-line image size can widen an orthographic view).
std::optional<std::string> cameraRayProblem(const Camera& camera, int width, int height);

}  // namespace rt
