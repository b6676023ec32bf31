#include "obj_loader.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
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
#include "obj_materials.h"
#include "obj_scan.h"

namespace rt {
namespace {

using obj::kNoSlot;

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

// The bytes of a file as a stream, read in place: tinyobjloader's input without a copy.
struct BytesStreamBuf : std::streambuf {
  BytesStreamBuf(char* data, size_t size) { setg(data, data, data + size); }
};

// How many vertices each face has, for faces tinyobjloader stored with their count modulo 256:
// `large` (from the scan) gives the true count of those.
struct FaceCounts {
  const std::vector<obj::LargeFace>& large;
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

struct ParsedObj {
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::string warn;
  size_t vertices = 0, texcoords = 0, normals = 0;
};

// Visits every face in file order as f(ordinal, corners, count), each corner's indices checked:
// a vertex index out of range throws naming the shape and face (the scan checked vt and vn by
// line; they are checked again here, as what tinyobjloader stored).
template <class Visit>
void forEachFace(const ParsedObj& p, const obj::ObjScan& scan, const std::string& name,
                 Visit&& visit) {
  // tinyobjloader starts a new shape at each group or object; number faces per shape name.
  std::unordered_map<std::string, size_t> facesBefore;
  FaceCounts counts{scan.large};
  for (const tinyobj::shape_t& shape : p.shapes) {
    const tinyobj::mesh_t& m = shape.mesh;
    const std::string shapeLabel =
        shape.name.empty() ? "unnamed shape" : "shape \"" + shape.name + "\"";
    size_t& faceBase = facesBefore[shape.name];
    size_t offset = 0;
    for (size_t f = 0; f < m.num_face_vertices.size(); ++f) {
      const size_t ordinal = counts.ordinal;
      const size_t count = counts.next(m.num_face_vertices[f]);
      auto fail = [&](const std::string& message) {
        throw InputError(name + ": " + shapeLabel + ", face " + std::to_string(faceBase + f + 1) +
                         ": " + message);
      };
      // tinyobjloader stores a face's vertex count in 8 bits; the scan gave the larger ones.
      if (count > m.indices.size() - offset) fail("its vertex count could not be read");
      const tinyobj::index_t* corners = m.indices.data() + offset;
      for (size_t k = 0; k < count; ++k) {
        const tinyobj::index_t& c = corners[k];
        if (c.vertex_index < 0) fail("relative vertex index points before the first vertex");
        if (size_t(c.vertex_index) >= p.vertices)
          fail("vertex index " + std::to_string(int64_t(c.vertex_index) + 1) + " out of range (" +
               std::to_string(p.vertices) + " vertices)");
        if (c.texcoord_index < -1 ||
            (c.texcoord_index >= 0 && size_t(c.texcoord_index) >= p.texcoords))
          fail("texture coordinate index out of range");
        if (c.normal_index < -1 || (c.normal_index >= 0 && size_t(c.normal_index) >= p.normals))
          fail("normal index out of range");
      }
      offset += count;
      if (count >= 3) visit(ordinal, corners, count);
    }
    if (offset != m.indices.size())
      throw InputError(name + ": " + shapeLabel + ": the faces' vertex counts could not be read");
    faceBase += m.num_face_vertices.size();
  }
}

ParsedObj parseWithTinyobj(std::vector<unsigned char>& bytes, const std::string& name) {
  BytesStreamBuf buffer(reinterpret_cast<char*>(bytes.data()), bytes.size());
  std::istream in(&buffer);
  ParsedObj p;
  std::vector<tinyobj::material_t> materials;
  std::string err;
  // No material reader: .mtl files are rt's to read (obj_materials.h). No triangulation by
  // tinyobjloader: it reads vertex positions before anyone has checked the indices.
  const bool ok = tinyobj::LoadObj(&p.attrib, &p.shapes, &materials, &p.warn, &err, &in,
                                   /*readMatFn=*/nullptr, /*triangulate=*/false);
  if (!ok) throw InputError(name + ": " + firstLine(err));
  p.vertices = p.attrib.vertices.size() / 3;
  p.texcoords = p.attrib.texcoords.size() / 2;
  p.normals = p.attrib.normals.size() / 3;
  if (p.vertices > UINT32_MAX) throw InputError(name + ": more than 2^32 vertices");
  return p;
}

// Which mesh each face goes to: by its usemtl run, the material that name has (or none).
struct MeshOfFace {
  const std::vector<obj::MaterialRun>& runs;
  const std::vector<uint32_t>& slotMaterial;  // empty without materials
  std::vector<uint32_t> meshOfMaterial;       // [materials]: none; ~0u: no mesh yet
  std::vector<uint32_t> meshMaterial{};       // per mesh: its material, or kObjNoMaterial
  size_t nextRun = 0;
  uint32_t slot = kNoSlot;

  uint32_t operator()(size_t ordinal) {
    while (nextRun < runs.size() && runs[nextRun].firstFace <= ordinal) slot = runs[nextRun++].slot;
    const uint32_t material = slot == kNoSlot ? kObjNoMaterial : slotMaterial[slot];
    uint32_t& mesh =
        meshOfMaterial[material == kObjNoMaterial ? meshOfMaterial.size() - 1 : material];
    if (mesh == ~0u) {
      mesh = uint32_t(meshMaterial.size());
      meshMaterial.push_back(material);
    }
    return mesh;
  }
  void restart() { nextRun = 0, slot = kNoSlot; }
};

// A mesh's face corners and the attributes they name (the first pass).
struct CornerCounts {
  size_t corners = 0, texcoords = 0, normals = 0;
  int64_t badNormal = -1;  // the first zero or non-finite vn a corner names
  bool useTexcoords() const { return corners > 0 && texcoords == corners; }
  bool useNormals() const { return corners > 0 && normals == corners && badNormal < 0; }
};

bool usableNormal(const std::vector<tinyobj::real_t>& n, size_t i) {
  const double x = n[3 * i], y = n[3 * i + 1], z = n[3 * i + 2];
  const double length = std::sqrt(x * x + y * y + z * z);
  return length > 0.0 && std::isfinite(length);
}

// The distinct (v, vt, vn) triples of one mesh, by open addressing: each maps to its vertex.
class VertexTable {
 public:
  explicit VertexTable(size_t corners) {
    size_t capacity = 16;
    while (capacity < 2 * corners) capacity *= 2;
    slots_.assign(capacity, ~0u);
  }
  // The vertex of `key`, and whether it was added now.
  uint32_t find(const glm::ivec3& key, bool& added) {
    const size_t mask = slots_.size() - 1;
    uint64_t h = uint64_t(uint32_t(key.x)) * 0x9E3779B97F4A7C15ull ^
                 uint64_t(uint32_t(key.y)) * 0xC2B2AE3D27D4EB4Full ^
                 uint64_t(uint32_t(key.z)) * 0x165667B19E3779F9ull;
    h ^= h >> 31;
    for (size_t i = size_t(h) & mask;; i = (i + 1) & mask) {
      if (slots_[i] == ~0u) {
        added = true;
        slots_[i] = uint32_t(keys_.size());
        keys_.push_back(key);
        return slots_[i];
      }
      if (keys_[slots_[i]] == key) {
        added = false;
        return slots_[i];
      }
    }
  }

 private:
  std::vector<uint32_t> slots_;
  std::vector<glm::ivec3> keys_;
};

// The warnings for attributes a mesh does not keep, once per file each.
void warnUnusedAttributes(const std::vector<CornerCounts>& meshes, std::string_view text,
                          const std::string& name, std::vector<std::string>& warnings) {
  bool partialT = false, partialN = false, bad = false;
  for (const CornerCounts& c : meshes) {
    if (!partialT && c.texcoords > 0 && c.texcoords < c.corners) {
      partialT = true;
      warnings.push_back(name + ": texture coordinates (vt) on " + std::to_string(c.texcoords) +
                         " of a mesh's " + std::to_string(c.corners) +
                         " face corners; not used (a mesh keeps them only when every corner has "
                         "one)");
    }
    if (!partialN && c.normals > 0 && c.normals < c.corners) {
      partialN = true;
      warnings.push_back(name + ": normals (vn) on " + std::to_string(c.normals) + " of a mesh's " +
                         std::to_string(c.corners) +
                         " face corners; not used (a mesh keeps them only when every corner has "
                         "one)");
    }
    if (!bad && c.badNormal >= 0 && c.normals == c.corners) {
      bad = true;
      warnings.push_back(name + ":" + std::to_string(obj::normalLine(text, size_t(c.badNormal))) +
                         ": a zero or non-finite normal (vn); the mesh's normals are not used "
                         "(geometric normals instead)");
    }
  }
}

// Builds the meshes from the parsed file: vertices as they are when no mesh needs more (one mesh,
// positions only: the file's vertex list, unchanged), else one per distinct (v, vt, vn) of each.
std::vector<TriangleMesh> buildMeshes(ParsedObj& p, const obj::ObjScan& scan, MeshOfFace& meshOf,
                                      std::string_view text, const std::string& name,
                                      std::vector<std::string>& warnings) {
  const auto& a = p.attrib;
  std::vector<CornerCounts> counts;
  forEachFace(p, scan, name, [&](size_t ordinal, const tinyobj::index_t* corners, size_t n) {
    const uint32_t mesh = meshOf(ordinal);
    if (mesh >= counts.size()) counts.resize(mesh + 1);
    CornerCounts& c = counts[mesh];
    c.corners += n;
    for (size_t k = 0; k < n; ++k) {
      c.texcoords += corners[k].texcoord_index >= 0;
      if (corners[k].normal_index < 0) continue;
      ++c.normals;
      if (c.badNormal < 0 && !usableNormal(a.normals, size_t(corners[k].normal_index)))
        c.badNormal = corners[k].normal_index;
    }
  });
  warnUnusedAttributes(counts, text, name, warnings);

  std::vector<TriangleMesh> meshes(counts.size());
  const bool single = counts.size() == 1 && !counts[0].useNormals() && !counts[0].useTexcoords();
  std::vector<VertexTable> tables;
  for (size_t m = 0; m < meshes.size() && !single; ++m) {
    if (counts[m].corners > UINT32_MAX) throw InputError(name + ": more than 2^32 vertices");
    tables.emplace_back(counts[m].corners);
  }
  if (single) {
    meshes[0].positions.reserve(p.vertices);
    for (size_t i = 0; i < p.vertices; ++i)
      meshes[0].positions.emplace_back(a.vertices[3 * i], a.vertices[3 * i + 1],
                                       a.vertices[3 * i + 2]);
    p.attrib = {};  // the faces' indices alone are needed now
  }
  meshOf.restart();
  std::vector<uint32_t> polygon;
  forEachFace(p, scan, name, [&](size_t ordinal, const tinyobj::index_t* corners, size_t n) {
    const uint32_t m = meshOf(ordinal);
    TriangleMesh& mesh = meshes[m];
    polygon.clear();
    for (size_t k = 0; k < n; ++k) {
      const tinyobj::index_t& c = corners[k];
      if (single) {
        polygon.push_back(uint32_t(c.vertex_index));
        continue;
      }
      const bool t = counts[m].useTexcoords(), nn = counts[m].useNormals();
      bool added = false;
      const uint32_t v = tables[m].find(
          {c.vertex_index, t ? c.texcoord_index : -1, nn ? c.normal_index : -1}, added);
      if (added) {
        const size_t i = size_t(c.vertex_index);
        mesh.positions.emplace_back(a.vertices[3 * i], a.vertices[3 * i + 1],
                                    a.vertices[3 * i + 2]);
        if (t) {
          const size_t j = size_t(c.texcoord_index);
          // OBJ's v points up the image; rt's (glTF's) v = 0 is the image's top row.
          mesh.texcoords[0].emplace_back(a.texcoords[2 * j], 1.0f - a.texcoords[2 * j + 1]);
        }
        if (nn) {
          const size_t j = size_t(c.normal_index);
          const glm::dvec3 d(a.normals[3 * j], a.normals[3 * j + 1], a.normals[3 * j + 2]);
          mesh.normals.push_back(glm::vec3(d / glm::length(d)));
        }
      }
      polygon.push_back(v);
    }
    triangulate(polygon.data(), n, mesh);
  });
  return meshes;
}

}  // namespace

ObjModel parseObjModel(std::vector<unsigned char>& bytes, const std::string& name,
                       const ObjMaterialSource* materials, std::vector<std::string>& warnings) {
  // The bytes are held once: scanned, edited and parsed in place.
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  const obj::ObjScan scan = obj::scanObj(text, name, materials != nullptr);
  obj::commentOutVertexWeights(
      std::span<char>(reinterpret_cast<char*>(bytes.data()), bytes.size()));
  ParsedObj parsed = parseWithTinyobj(bytes, name);

  ObjModel model;
  obj::ObjMaterials table;
  if (materials && !scan.materialNames.empty()) {
    table = obj::readObjMaterials(scan, materials->files, materials->folder, name, warnings);
    model.materials = std::move(table.materials);
    model.materialNames = std::move(table.names);
    model.images = std::move(table.images);
  }
  MeshOfFace meshOf{scan.runs, table.slotMaterial,
                    std::vector<uint32_t>(model.materials.size() + 1, ~0u)};
  model.meshes = buildMeshes(parsed, scan, meshOf, text, name, warnings);
  for (size_t m = 0; m < model.meshes.size(); ++m) {
    const uint32_t material = meshOf.meshMaterial[m];
    model.meshes[m].material = material;
    model.meshes[m].name =
        model.meshes.size() == 1 ? name
        : material == kObjNoMaterial
            ? name + " (no material)"
            : name + " (usemtl " + printable(model.materialNames[material]) + ")";
  }
  // The other warnings concern materials, normals and texcoords (read here) or vertex indices
  // (checked above).
  if (const size_t degenerate = countOccurrences(parsed.warn, "Degenerated face"))
    warnings.push_back(name + ": skipped " + std::to_string(degenerate) +
                       " faces with fewer than 3 vertices");
  return model;
}

TriangleMesh parseObj(std::vector<unsigned char>& bytes, const std::string& name,
                      std::vector<std::string>& warnings) {
  ObjModel model = parseObjModel(bytes, name, nullptr, warnings);
  if (model.meshes.empty()) {
    TriangleMesh mesh;
    mesh.name = name;
    return mesh;
  }
  model.meshes[0].material = 0;
  return std::move(model.meshes[0]);
}

TriangleMesh loadObj(const std::filesystem::path& file, std::vector<std::string>& warnings) {
  // Opened, then checked as what was opened: a regular file (not a directory, FIFO or device such
  // as /dev/zero, which never ends) within the size cap, read in a bounded loop.
  std::vector<unsigned char> bytes;
  if (std::string error; !readModelFile(file, bytes, error))
    throw InputError(file.string() + ": cannot open: " + error);
  return parseObj(bytes, file.string(), warnings);
}

std::vector<TriangleMesh> adoptObjModel(ObjModel& model, const std::string& prefix,
                                        uint32_t fallback, Scene& scene) {
  const auto base = uint32_t(scene.materials.size());
  const auto imageBase = int32_t(scene.images.size());
  for (size_t i = 0; i < model.materials.size(); ++i) {
    Material m = model.materials[i];
    if (m.diffuseTexture.valid()) m.diffuseTexture.image += imageBase;
    scene.materials.push_back(m);
    scene.materialNames.push_back(prefix + ":" + model.materialNames[i]);
  }
  for (TextureImage& image : model.images) scene.images.push_back(std::move(image));
  for (TriangleMesh& mesh : model.meshes)
    mesh.material = mesh.material == kObjNoMaterial ? fallback : base + mesh.material;
  return std::move(model.meshes);
}

Scene loadObjScene(const std::filesystem::path& file, std::vector<std::string>& warnings,
                   const FileAccess& access) {
  Scene scene;
  scene.name = file.stem().string();
  scene.materials.assign(1, Material{});
  scene.materialNames.assign(1, "default");
  FileAccess files = access;
  std::vector<unsigned char> bytes;
  readLoadedFile(file, files, bytes);
  const ObjMaterialSource source{*files.scene, file.parent_path()};
  ObjModel model = parseObjModel(bytes, file.string(), &source, warnings);
  bytes = {};
  for (TriangleMesh& mesh : adoptObjModel(model, file.filename().string(), 0, scene)) {
    removeInvalidTriangles(mesh, warnings);
    if (!mesh.triangles.empty()) scene.meshes.push_back(std::move(mesh));
  }
  if (scene.meshes.empty()) warnings.push_back(file.string() + ": no triangles to render");
  scene.image.width = kModelImageWidth;
  scene.image.height = kModelImageHeight;
  frameBuiltGeometry(scene, kModelFovYDegrees, file.string());
  addHeadlight(scene);
  return scene;
}

}  // namespace rt
