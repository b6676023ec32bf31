// Wavefront OBJ geometry as one triangle mesh; materials (.mtl), normals and texcoords are ignored.
// An OBJ file alone is a scene too.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "scene.h"

namespace rt {

// Reads every shape of `file` into one mesh named after the path, triangulating polygons
// (quads along the shorter diagonal, larger polygons as fans, faces of any size). Every vertex
// index is checked: one out of range throws InputError naming the file, the shape and the 1-based
// face number. A missing or unreadable file throws InputError naming it. Degenerate triangles are
// kept: removeInvalidTriangles (mesh_validation.h) drops them.
TriangleMesh loadObj(const std::filesystem::path& file, std::vector<std::string>& warnings);

// As loadObj, from a file's bytes already read (changed in place: `vw` lines become comments);
// `name` names the file in messages and the mesh.
TriangleMesh parseObj(std::vector<unsigned char>& bytes, const std::string& name,
                      std::vector<std::string>& warnings);

// An OBJ file as the whole scene (`rt render model.obj`): its mesh with the default material,
// validated as a JSON scene's, and, as a glTF file without camera and lights gets, the default
// framing at 640 × 480 and a headlight.
Scene loadObjScene(const std::filesystem::path& file, std::vector<std::string>& warnings);

}  // namespace rt
