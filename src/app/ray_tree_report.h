// --pixel: trace one pixel's centre ray with every spawned ray recorded, and print the tree.
#pragma once

#include <cstdio>
#include <vector>

#include "camera_shader.h"
#include "integrator.h"
#include "intersector.h"
#include "scene.h"

namespace rt {

// The ray tree of pixel (x, y)'s centre ray, in the order rays were spawned (depth-first); with
// eye-light shading, the camera ray alone.
std::vector<RayRecord> tracePixel(const Scene& scene, const Intersector& intersector, int x, int y,
                                  Color& pixel, CameraShading shading = CameraShading::Whitted);

// One line per ray, indented by depth: kind, origin, direction, what it hit at which t, its path
// weight and what it contributes to the pixel.
void printRayTree(std::FILE* out, const Scene& scene, int x, int y,
                  const std::vector<RayRecord>& rays, const Color& pixel);

}  // namespace rt
