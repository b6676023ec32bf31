#include "obj_loader.h"

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <istream>
#include <span>
#include <streambuf>
#include <string_view>
#include <unordered_map>

#include <tiny_obj_loader.h>

#include "input_error.h"
#include "mesh_validation.h"
#include "model_files.h"
#include "model_framing.h"

namespace rt {
namespace {

std::string firstLine(const std::string& text) {
  const size_t end = text.find_first_of("\r\n");
  return end == std::string::npos ? text : text.substr(0, end);
}

size_t countOccurrences(const std::string& text, const std::string& word) {
  size_t count = 0;
  for (size_t at = text.find(word); at != std::string::npos; at = text.find(word, at + 1)) ++count;
  return count;
}

double squaredDistance(const glm::vec3& a, const glm::vec3& b) {
  const glm::dvec3 d = glm::dvec3(b) - glm::dvec3(a);
  return d.x * d.x + d.y * d.y + d.z * d.z;
}

// Splits one polygon (indices already checked) into triangles appended to the mesh.
void triangulate(const uint32_t* v, size_t count, TriangleMesh& mesh) {
  if (count == 4) {
    // Same split as tinyobjloader: along the shorter diagonal, which suits non-planar quads.
    const auto& p = mesh.positions;
    if (squaredDistance(p[v[0]], p[v[2]]) < squaredDistance(p[v[1]], p[v[3]])) {
      mesh.triangles.emplace_back(v[0], v[1], v[2]);
      mesh.triangles.emplace_back(v[0], v[2], v[3]);
    } else {
      mesh.triangles.emplace_back(v[0], v[1], v[3]);
      mesh.triangles.emplace_back(v[1], v[2], v[3]);
    }
    return;
  }
  for (size_t k = 1; k + 1 < count; ++k) mesh.triangles.emplace_back(v[0], v[k], v[k + 1]);
}

// Where the line starting at `at` ends, as tinyobjloader splits lines: at '\n', '\r' or "\r\n";
// `next` is where the following line starts.
size_t lineEnd(std::string_view text, size_t at, size_t& next) {
  size_t end = at;
  while (end < text.size() && text[end] != '\n' && text[end] != '\r') ++end;
  next = end + (end + 1 < text.size() && text[end] == '\r' && text[end + 1] == '\n' ? 2 : 1);
  return end;
}

// A face of more than 255 vertices: tinyobjloader keeps only its count modulo 256.
struct LargeFace {
  size_t ordinal;  // among the faces of 3 or more vertices, in file order
  size_t count;
};

// Checks the indices of the face vertex at `i` ("v", "v/t", "v//n", "v/t/n") and returns where it
// ends. tinyobjloader reads face indices with atoi, which wraps values beyond int: refuse those
// here, naming the line, before it can turn 4294967299 into a valid-looking 3.
size_t checkFaceVertex(std::string_view text, size_t i, size_t end, size_t line,
                       const std::string& name) {
  while (i < end && text[i] != ' ' && text[i] != '\t') {
    while (i < end && text[i] == '/') ++i;
    const size_t start = i;
    if (i < end && (text[i] == '-' || text[i] == '+')) ++i;
    int64_t value = 0;
    bool tooLarge = false;
    while (i < end && text[i] >= '0' && text[i] <= '9') {
      value = value * 10 + (text[i] - '0');
      if (value > INT32_MAX) tooLarge = true, value = INT32_MAX;
      ++i;
    }
    if (tooLarge)
      throw InputError(name + ":" + std::to_string(line) + ": face index " +
                       std::string(text.substr(start, std::min<size_t>(i - start, 24))) +
                       " out of range");
    // skip anything else
    while (i < end && text[i] != ' ' && text[i] != '\t' && text[i] != '/') ++i;
  }
  return i;
}

// One pass over the face lines, as tinyobjloader splits lines (at '\n', '\r', "\r\n"), faces
// ("f" after blanks, then a blank) and vertices (blank-separated, up to the line's end or a NUL),
// each vertex's indices checked. Returns the faces of more than 255 vertices.
std::vector<LargeFace> scanFaceLines(std::string_view text, const std::string& name) {
  std::vector<LargeFace> large;
  size_t line = 1, faces = 0;
  for (size_t at = 0, next = 0; at < text.size(); at = next, ++line) {
    size_t end = lineEnd(text, at, next);
    size_t i = at;
    while (i < end && (text[i] == ' ' || text[i] == '\t')) ++i;
    if (!(i + 1 < end && text[i] == 'f' && (text[i + 1] == ' ' || text[i + 1] == '\t'))) continue;
    end = size_t(
        std::find(text.begin() + std::ptrdiff_t(i), text.begin() + std::ptrdiff_t(end), '\0') -
        text.begin());
    size_t vertices = 0;
    for (i += 1; i < end;) {
      while (i < end && (text[i] == ' ' || text[i] == '\t')) ++i;
      if (i < end) ++vertices;
      i = checkFaceVertex(text, i, end, line, name);
    }
    if (vertices > 255) large.push_back({faces, vertices});
    if (vertices >= 3) ++faces;
  }
  return large;
}

// Skin weights (tinyobjloader's "vw" lines) are not used, and its parser converts their joint
// index from a float to int unchecked (undefined for 1e40: found by fuzzing). Each such line
// becomes a comment before parsing, keeping the line numbers.
void commentOutVertexWeights(std::span<char> text) {
  for (size_t at = 0, next = 0; at < text.size(); at = next) {
    const size_t end = lineEnd(std::string_view(text.data(), text.size()), at, next);
    size_t i = at;
    while (i < end && (text[i] == ' ' || text[i] == '\t')) ++i;
    if (i + 2 < end && text[i] == 'v' && text[i + 1] == 'w' &&
        (text[i + 2] == ' ' || text[i + 2] == '\t'))
      text[i] = '#';
  }
}

// The bytes of a file as a stream, read in place: tinyobjloader's input without a copy.
struct BytesStreamBuf : std::streambuf {
  BytesStreamBuf(char* data, size_t size) { setg(data, data, data + size); }
};

// Where each face's vertices start and how many it has, for faces tinyobjloader stored with
// their count modulo 256: `large` (from scanFaceLines) gives the true count of those. Throws when
// the counts cannot be reconciled with the indices.
struct FaceCounts {
  const std::vector<LargeFace>& large;
  size_t nextLarge = 0, ordinal = 0;
  size_t next(unsigned char stored) {
    size_t count = stored;
    if (nextLarge < large.size() && large[nextLarge].ordinal == ordinal &&
        large[nextLarge].count % 256 == stored)
      count = large[nextLarge++].count;
    if (count >= 3) ++ordinal;
    return count;
  }
};

}  // namespace

TriangleMesh parseObj(std::vector<unsigned char>& bytes, const std::string& name,
                      std::vector<std::string>& warnings) {
  // The bytes are held once: scanned, edited and parsed in place.
  const std::vector<LargeFace> large = scanFaceLines(
      std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), name);
  commentOutVertexWeights(std::span<char>(reinterpret_cast<char*>(bytes.data()), bytes.size()));
  BytesStreamBuf buffer(reinterpret_cast<char*>(bytes.data()), bytes.size());
  std::istream in(&buffer);

  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::string warn, err;
  // No material reader: .mtl files are not opened. No triangulation by tinyobjloader: it reads
  // vertex positions before anyone has checked the indices.
  const bool ok = tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &in,
                                   /*readMatFn=*/nullptr, /*triangulate=*/false);
  if (!ok) throw InputError(name + ": " + firstLine(err));

  TriangleMesh mesh;
  mesh.name = name;
  const size_t vertexCount = attrib.vertices.size() / 3;
  if (vertexCount > UINT32_MAX) throw InputError(name + ": more than 2^32 vertices");
  mesh.positions.reserve(vertexCount);
  for (size_t i = 0; i < vertexCount; ++i)
    mesh.positions.emplace_back(attrib.vertices[3 * i], attrib.vertices[3 * i + 1],
                                attrib.vertices[3 * i + 2]);
  attrib = {};

  // tinyobjloader starts a new shape at each material change; number faces per shape name.
  std::unordered_map<std::string, size_t> facesBefore;
  std::vector<uint32_t> polygon;
  FaceCounts counts{large};
  for (const tinyobj::shape_t& shape : shapes) {
    const tinyobj::mesh_t& m = shape.mesh;
    const std::string shapeLabel =
        shape.name.empty() ? "unnamed shape" : "shape \"" + shape.name + "\"";
    size_t& faceBase = facesBefore[shape.name];
    size_t offset = 0;
    for (size_t f = 0; f < m.num_face_vertices.size(); ++f) {
      const size_t count = counts.next(m.num_face_vertices[f]);
      auto fail = [&](const std::string& message) {
        throw InputError(name + ": " + shapeLabel + ", face " + std::to_string(faceBase + f + 1) +
                         ": " + message);
      };
      // tinyobjloader stores a face's vertex count in 8 bits; the scan gave the larger ones.
      if (count > m.indices.size() - offset) fail("its vertex count could not be read");
      polygon.clear();
      for (size_t k = 0; k < count; ++k) {
        const int index = m.indices[offset + k].vertex_index;
        if (index < 0) fail("relative vertex index points before the first vertex");
        if (static_cast<size_t>(index) >= vertexCount)
          fail("vertex index " + std::to_string(static_cast<int64_t>(index) + 1) +
               " out of range (" + std::to_string(vertexCount) + " vertices)");
        polygon.push_back(static_cast<uint32_t>(index));
      }
      offset += count;
      if (count >= 3) triangulate(polygon.data(), count, mesh);
    }
    if (offset != m.indices.size())
      throw InputError(name + ": " + shapeLabel + ": the faces' vertex counts could not be read");
    faceBase += m.num_face_vertices.size();
  }

  // The other warnings concern materials, normals and texcoords (unused) or vertex indices
  // (checked above).
  if (const size_t degenerate = countOccurrences(warn, "Degenerated face"))
    warnings.push_back(name + ": skipped " + std::to_string(degenerate) +
                       " faces with fewer than 3 vertices");
  return mesh;
}

TriangleMesh loadObj(const std::filesystem::path& file, std::vector<std::string>& warnings) {
  // Opened, then checked as what was opened: a regular file (not a directory, FIFO or device such
  // as /dev/zero, which never ends) within the size cap, read in a bounded loop.
  std::vector<unsigned char> bytes;
  if (std::string error; !readModelFile(file, bytes, error))
    throw InputError(file.string() + ": cannot open: " + error);
  return parseObj(bytes, file.string(), warnings);
}

Scene loadObjScene(const std::filesystem::path& file, std::vector<std::string>& warnings) {
  Scene scene;
  scene.name = file.stem().string();
  scene.materials.assign(1, Material{});
  scene.materialNames.assign(1, "default");
  TriangleMesh mesh = loadObj(file, warnings);
  removeInvalidTriangles(mesh, warnings);
  if (mesh.triangles.empty())
    warnings.push_back(file.string() + ": no triangles to render");
  else
    scene.meshes.push_back(std::move(mesh));
  scene.image.width = kModelImageWidth;
  scene.image.height = kModelImageHeight;
  frameBuiltGeometry(scene, kModelFovYDegrees, file.string());
  addHeadlight(scene);
  return scene;
}

}  // namespace rt
