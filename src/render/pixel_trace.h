// One pixel's centre ray traced with every spawned ray recorded (rt render --pixel,
// rt.trace_pixel).
#pragma once

#include <vector>

#include "camera_shader.h"
#include "integrator.h"
#include "intersector.h"
#include "scene.h"

namespace rt {

// The ray tree of pixel (x, y)'s centre ray, in the order rays were spawned (depth-first); with
// eye-light shading, the camera ray alone. `pixel` gets the ray's value.
std::vector<RayRecord> tracePixel(const Scene& scene, const Intersector& intersector, int x, int y,
                                  Color& pixel, CameraShading shading = CameraShading::Whitted);

}  // namespace rt
