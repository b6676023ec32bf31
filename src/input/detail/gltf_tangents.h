// Tangents for normal-mapped glTF primitives: TANGENT as the file gives it, placed like the
// normals, or generated with MikkTSpace (geometry/tangent_space.h) where the file has none, as the
// glTF specification asks.
#pragma once

#include <string>

#include "gltf_buffers.h"
#include "gltf_context.h"
#include "scene.h"

namespace rt::gltf {

// Fills mesh.tangents (per vertex, from g.tangents carried by `transform`) or mesh.cornerTangents
// (generated from the mesh's positions, normals and the normal texture's texture coordinates) when
// `material` has a normal texture; nothing otherwise. Called once the mesh's triangles are final.
// A TANGENT with non-finite or zero vectors is replaced by generated tangents, with a warning; a
// normal texture on a primitive without its texture coordinates warns and maps nothing.
void addTangents(const Context& c, const Geometry& g, const AffineTransform& transform,
                 const Material& material, const std::string& path, TriangleMesh& mesh);

}  // namespace rt::gltf
