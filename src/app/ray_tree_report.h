// --pixel: trace one pixel's centre ray with every spawned ray recorded, and print the tree.
#pragma once

#include <cstdio>
#include <vector>

#include "integrator.h"
#include "pixel_trace.h"
#include "scene.h"

namespace rt {

// One line per ray, indented by depth: kind, origin, direction, what it hit at which t, its path
// weight and what it contributes to the pixel.
void printRayTree(std::FILE* out, const Scene& scene, int x, int y,
                  const std::vector<RayRecord>& rays, const Color& pixel);

}  // namespace rt
