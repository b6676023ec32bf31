// What a model file (glTF or OBJ) given as the whole scene gets when it brings no camera or no
// light of its own: the default framing of its geometry and a headlight.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "bounds3d.h"
#include "mesh_validation.h"
#include "scene.h"

namespace rt {

// A model file's image size unless its camera or the command line says otherwise.
inline constexpr int kModelImageWidth = 640;
inline constexpr int kModelImageHeight = 480;
inline constexpr double kModelFovYDegrees = 45.0;  // the default framing's vertical field of view

// The box around the vertices the triangles use (each visited once; a file may carry others),
// counting only those validation keeps: finite and within ±kMaxCoordinate. Empty when none is
// left. Indices must be in range.
template <class Positions>  // std::vector<glm::dvec3> (decoded) or a mesh's PaddedVec3Array
Bounds3d usedBounds(const Positions& positions, const std::vector<glm::uvec3>& triangles) {
  std::vector<uint8_t> used(positions.size(), 0);
  for (const glm::uvec3& t : triangles) used[t.x] = used[t.y] = used[t.z] = 1;
  Bounds3d box;
  for (size_t v = 0; v < positions.size(); ++v) {
    const glm::dvec3 q(positions[v]);
    if (!used[v] || !(std::abs(q.x) <= kMaxCoordinate && std::abs(q.y) <= kMaxCoordinate &&
                      std::abs(q.z) <= kMaxCoordinate))
      continue;
    box.extend(q);
  }
  return box;
}

// The default framing: the whole of the scene's meshes and instances in a view of fovDegrees,
// looking at their centre from the front (+z), raised by atan(1/4), at the scene's image size.
// Throws InputError naming `file` when that would put a camera ray out of the ray range
// (camera_frame.h): the eye beyond ±1.844e18, or no finite eye at all.
void frameBuiltGeometry(Scene& scene, double fovDegrees, const std::string& file);

// With no light in the scene, a point light at the camera, intensity 1, no falloff.
void addHeadlight(Scene& scene);

}  // namespace rt
