// glTF buffer bytes read through accessors, every range bounds-checked before it is read.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "color.h"
#include "gltf_context.h"

namespace rt::gltf {

// A checked window of bytes: elements `stride` apart from `data`.
struct ByteRange {
  const unsigned char* data = nullptr;
  size_t stride = 0;
};

// Checks bufferView `viewIndex` lies in its buffer and that count elements of elementSize,
// stride apart from byte `offset` of the view, lie inside it; `path` names the referrer.
ByteRange checkedRange(const Context& c, const std::string& path, int viewIndex, size_t offset,
                       size_t count, size_t elementSize, size_t stride);

// Accessor `index`, all its components per element, sparse substitution applied: decoded on
// its first read (charged to the file's budget, Context::chargeDecoded) and kept for the load.
// `types` lists the permitted element types, `allowed` the permitted component types.
// Out is double (n per element), uint32_t for indices (whose component types all fit it
// exactly), or glm::dvec3 for VEC3 attributes (one per element).
template <class Out = double>
const std::vector<Out>& readAccessor(const Context& c, int index, const std::string& referrer,
                                     const std::vector<int>& types,
                                     const std::vector<int>& allowed);

// One primitive's geometry in its mesh's space. The arrays belong to the load's cache
// (Context::decoded): each is decoded once per file however many primitives and nodes use it.
struct Geometry {
  const std::vector<glm::dvec3>* positions = nullptr;
  const std::vector<glm::dvec3>* normals = nullptr;  // none, or one per position
  const std::vector<Color>* colors = nullptr;        // none, or one per position
  const std::vector<glm::vec2>* texcoords[2] = {};   // each none, or one per position
  const std::vector<double>* tangents = nullptr;     // TANGENT: none, or 4 per position
  const std::vector<glm::uvec3>* triangles = nullptr;
  bool badNormals = false;
};

Geometry readGeometry(const Context& c, size_t meshIndex, size_t primIndex);

}  // namespace rt::gltf
