// Triangles Embree would mishandle or that can never be hit are removed before rendering.
#pragma once

#include <string>
#include <vector>

#include "scene.h"

namespace rt {

// Coordinates beyond this magnitude make Embree drop the primitive silently.
inline constexpr double kMaxCoordinate = 1.8e18;

// Drops triangles with an out-of-range index, a non-finite vertex, a coordinate beyond
// kMaxCoordinate, or zero area (edge cross product exactly zero in double), keeping the
// order of the rest. Adds one warning per mesh that lost any, with counts by reason.
// Unreferenced vertices are kept.
void removeInvalidTriangles(TriangleMesh& mesh, std::vector<std::string>& warnings);

}  // namespace rt
