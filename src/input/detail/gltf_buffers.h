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

// Reads accessor `index`, all its components per element, sparse substitution applied.
// `types` lists the permitted element types, `allowed` the permitted component types.
// Out is double (n per element), uint32_t for indices (whose component types all fit it
// exactly), or glm::dvec3 for VEC3 attributes (one per element).
template <class Out = double>
std::vector<Out> readAccessor(const Context& c, int index, const std::string& referrer,
                              const std::vector<int>& types, const std::vector<int>& allowed);

// One primitive's geometry in its mesh's space, decoded once however many nodes place it.
struct Geometry {
  std::vector<glm::dvec3> positions;
  std::vector<glm::dvec3> normals;      // empty or one per position
  std::vector<Color> colors;            // empty or one per position
  std::vector<glm::vec2> texcoords[2];  // each empty or one per position
  std::vector<glm::uvec3> triangles;
  bool badNormals = false;
};

Geometry readGeometry(const Context& c, size_t meshIndex, size_t primIndex);

}  // namespace rt::gltf
