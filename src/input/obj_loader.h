// Wavefront OBJ geometry as triangle meshes with their normals (vn) and texture coordinates (vt),
// and, where asked, the materials its .mtl files give them (mtllib, usemtl). An OBJ file alone is
// a scene too. The rules: docs/scene-format.md, OBJ.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "model_files.h"
#include "scene.h"

namespace rt {

// A mesh whose faces use no material of the file's (none named, or none defined): the object's.
inline constexpr uint32_t kObjNoMaterial = ~0u;

// An OBJ file's meshes: one per material its faces use, each mesh's `material` an index into
// `materials` or kObjNoMaterial; `images` are the materials' decoded map_Kd textures.
struct ObjModel {
  std::vector<TriangleMesh> meshes;
  std::vector<Material> materials;
  std::vector<std::string> materialNames;
  std::vector<TextureImage> images;
};

// Where the .mtl files an OBJ names are read: through the scene's files, relative to the OBJ's
// folder.
struct ObjMaterialSource {
  SceneFiles& files;
  std::filesystem::path folder;
};

// Reads the OBJ file's bytes (`name` names it in messages and meshes; the bytes are changed in
// place: `vw` lines become comments), triangulating polygons (quads along the shorter diagonal,
// larger polygons as fans, faces of any size). A vertex is a distinct (v, vt, vn) triple;
// normals and texture coordinates are kept for a mesh only when every face corner of it has one.
// Every index is checked: one out of range throws InputError naming the file and the line, or for
// vertex indices the shape and the 1-based face number. Degenerate triangles are kept:
// removeInvalidTriangles (mesh_validation.h) drops them. With `materials`, its mtllib files are
// read and the faces split by usemtl into one mesh per material; without, usemtl and mtllib are
// not read and the file is one mesh.
ObjModel parseObjModel(std::vector<unsigned char>& bytes, const std::string& name,
                       const ObjMaterialSource* materials, std::vector<std::string>& warnings);

// The file's geometry as one mesh (parseObjModel without materials).
TriangleMesh parseObj(std::vector<unsigned char>& bytes, const std::string& name,
                      std::vector<std::string>& warnings);

// As parseObj, from the file (named by the user: opened as named). A missing or unreadable file
// throws InputError naming it.
TriangleMesh loadObj(const std::filesystem::path& file, std::vector<std::string>& warnings);

// Moves the model's materials and images into the scene (the materials named
// "<prefix>:<name>") and returns its meshes with their materials as the scene's: a mesh without
// one gets `fallback`.
std::vector<TriangleMesh> adoptObjModel(ObjModel& model, const std::string& prefix,
                                        uint32_t fallback, Scene& scene);

// An OBJ file as the whole scene (`rt render model.obj`): its meshes with their .mtl materials or
// the default material, validated as a JSON scene's, and, as a glTF file without camera and
// lights gets, the default framing at 640 × 480 and a headlight.
Scene loadObjScene(const std::filesystem::path& file, std::vector<std::string>& warnings,
                   const FileAccess& access = {});

}  // namespace rt
