// One pass over an OBJ file's lines before tinyobjloader parses it, splitting lines and face
// vertices as tinyobjloader does: what it reads unchecked (face indices beyond int, texture
// coordinate and normal indices), what it keeps only in part (faces of more than 255 vertices)
// and what rt reads itself (usemtl and mtllib), each found with its line for messages.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace rt::obj {

// A face of more than 255 vertices: tinyobjloader keeps only its count modulo 256.
struct LargeFace {
  size_t ordinal;  // among the faces of 3 or more vertices, in file order
  size_t count;
};

// No usemtl yet, or one naming no defined material: the object's own material.
inline constexpr uint32_t kNoSlot = ~0u;

// From face `firstFace` (an ordinal as LargeFace's) on, faces use the material named
// ObjScan::materialNames[slot], or none (kNoSlot).
struct MaterialRun {
  size_t firstFace;
  uint32_t slot;
};

// A file an mtllib line names, as written, and that line.
struct MaterialLibrary {
  std::string name;
  size_t line;
};

// The distinct material names one OBJ file may use: more is an error naming the line (each
// becomes a mesh of its own).
inline constexpr size_t kMaxObjMaterials = 65536;
// The distinct files its mtllib lines may name.
inline constexpr size_t kMaxObjLibraries = 1024;

struct ObjScan {
  std::vector<LargeFace> large;
  size_t faces = 0;  // of 3 or more vertices
  // Only when materials are read: usemtl runs in face order, the distinct usemtl names in order
  // of first use, and the distinct mtllib names in file order.
  std::vector<MaterialRun> runs;
  std::vector<std::string> materialNames;
  std::vector<MaterialLibrary> libraries;
};

// Scans `text` (the file `name`). Throws InputError "<name>:<line>: …" for a face index beyond
// int, and for a texture coordinate or normal index out of range or pointing before the first
// one. With `materials`, also reads usemtl and mtllib lines.
ObjScan scanObj(std::string_view text, const std::string& name, bool materials);

// Skin weights (tinyobjloader's "vw" lines) are not used, and its parser converts their joint
// index from a float to int unchecked (undefined for 1e40: found by fuzzing). Each such line
// becomes a comment before parsing, keeping the line numbers.
void commentOutVertexWeights(std::span<char> text);

// The 1-based line of the `index`-th (0-based) "vn" line of `text`, for messages; 0 if none.
size_t normalLine(std::string_view text, size_t index);

}  // namespace rt::obj
