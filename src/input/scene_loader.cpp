#include "scene_loader.h"

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstring>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>
#include <unordered_map>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "camera_frame.h"
#include "error_list.h"
#include "gltf_loader.h"
#include "input_error.h"
#include "json_reader.h"
#include "mesh_validation.h"
#include "model_files.h"
#include "obj_loader.h"
#include "scene_entries.h"
#include "scene_keys.h"
#include "scene_values.h"
#include "texel_budget.h"
#include "transform_reader.h"

namespace rt {
namespace {

namespace fs = std::filesystem;
using namespace scene_values;

// The materials' names and their indices. Incomplete when the section could not be read as a
// whole: a name not found then goes unreported, the section's own error saying why.
struct MaterialTable {
  std::unordered_map<std::string, uint32_t> index;
  bool complete = true;
};

std::string readFile(const fs::path& file) {
  std::vector<unsigned char> bytes;
  if (std::string error; !readModelFile(file, bytes, error))
    throw InputError(file.string() + ": cannot open: " + error);
  return std::string(bytes.begin(), bytes.end());
}

// A scene whose camera lies farther than kRecentreBeyond (scene.h) from the origin in any
// coordinate is re-centred on the camera: its coordinates are taken relative to the camera's
// position, in double, before their one rounding to float, so the geometry near the camera keeps
// float's full precision. Scenes nearer the origin are kept exactly as written.

glm::dvec3 recentreOrigin(const JsonValue& root) {
  const auto camera = root.find("camera");
  if (!camera || !camera->json().is_object()) return glm::dvec3(0.0);
  const auto from = camera->find("from");
  if (!from) return glm::dvec3(0.0);
  position(*from);  // the range checks, with their messages
  const glm::dvec3 eye = from->asDVec3();
  return glm::any(glm::greaterThan(glm::abs(eye), glm::dvec3(kRecentreBeyond))) ? eye
                                                                                : glm::dvec3(0.0);
}

// ---- sections ----

void readImage(const JsonValue& image, ImageSettings& render) {
  image.allowKeys(scene_keys::kImage);
  render.width = integerIn(image, "width", render.width, 1, 32768);
  render.height = integerIn(image, "height", render.height, 1, 32768);
  if (const auto aa = image.find("aa")) render.aa = named(*aa, kAntialiasingNames);
  render.spp = integerIn(image, "spp", render.spp, 1, kMaxSpp);
  render.aaThreshold = nonNegative(image, "aa_threshold", render.aaThreshold);
  render.aaDepth = integerIn(image, "aa_depth", render.aaDepth, 0, kMaxAaDepth);
}

void readCamera(const JsonValue& section, Camera& camera, const glm::dvec3& origin,
                const ImageSettings& image) {
  section.allowKeys(scene_keys::kCamera);
  if (const auto projection = section.find("projection"))
    camera.projection = named(*projection, kProjectionNames);
  if (const auto height = section.find("height")) {
    if (camera.projection != Projection::Orthographic)
      height->fail("applies to orthographic cameras only");
    camera.orthoHeight = height->asFloat();
    if (!(camera.orthoHeight > 0.0f && std::isfinite(camera.orthoHeight)))
      height->fail("must be a positive number (the view's height in scene units), got " +
                   height->describe());
  }
  if (camera.projection == Projection::Orthographic && section.find("fov_y"))
    section.find("fov_y")->fail("applies to perspective cameras only");
  camera.from = position(section, "from", camera.from, origin);
  camera.to = position(section, "to", camera.to, origin);
  camera.up = section.getVec3("up", camera.up);
  if (const auto fov = section.find("fov_y")) {
    camera.fovY = fov->asFloat();
    if (!(camera.fovY > 0.0f && camera.fovY < 180.0f))
      fov->fail("must be in (0, 180) degrees, got " + fov->describe());
  }

  const glm::dvec3 forward = glm::dvec3(camera.to) - glm::dvec3(camera.from);
  if (forward == glm::dvec3(0.0)) {
    auto member = section.find("to");
    if (!member) member = section.find("from");
    (member ? *member : section).fail("\"from\" and \"to\" are the same point: no view direction");
  }
  const auto upMember = section.find("up");
  const glm::dvec3 up(camera.up);
  if (up == glm::dvec3(0.0))
    (upMember ? *upMember : section).fail("must be non-zero, got [0, 0, 0]");
  // Parallel within double rounding leaves the camera without a sideways axis.
  if (glm::length(glm::cross(glm::normalize(up), glm::normalize(forward))) < 1e-9) {
    if (upMember) upMember->fail("is parallel to the view direction (to - from)");
    section.fail(
        "the default up [0, 1, 0] is parallel to the view direction (to - from); set \"up\"");
  }
  // Every camera ray within the range a backend takes, at the file's image size.
  if (const auto problem = cameraRayProblem(camera, image.width, image.height)) {
    const auto height = section.find("height");
    (camera.projection == Projection::Orthographic && height ? *height : section).fail(*problem);
  }
}

// section[key], when present, as one of `names` (its message names the value as `what`).
template <class Enum, size_t N>
void readEnum(const JsonValue& section, const char* key, const char* what,
              const EnumName<Enum> (&names)[N], Enum& out) {
  const auto member = section.find(key);
  if (!member) return;
  const auto value = enumFromName(names, member->asString());
  if (!value)
    member->fail(std::string("unknown ") + what + " " + Json(member->asString()).dump() +
                 " (expected " + joinNames(names, ", ", " or ") + ")");
  out = *value;
}

void readRender(const JsonValue& section, WhittedSettings& render) {
  section.allowKeys(scene_keys::kRender);
  render.maxDepth = integerIn(section, "max_depth", render.maxDepth, 0, kMaxDepth);
  render.minWeight = nonNegative(section, "min_weight", render.minWeight);
  render.rayBudget = integerIn(section, "ray_budget", render.rayBudget, 1, kMaxRayBudget);
  render.ambient = color(section, "ambient", render.ambient);
  render.background = color(section, "background", render.background);
  readEnum(section, "specular_model", "specular model", kSpecularModelNames, render.specularModel);
  readEnum(section, "texture_filter", "texture filter", kTextureFilteringNames,
           render.textureFilter);
}

// materials[0] is the file's "default" if it has one, the built-in default otherwise;
// the others follow in file order. An entry with an error keeps its name, so that the objects
// naming it report nothing more.
MaterialTable readMaterials(const std::optional<JsonValue>& section, const fs::path& sceneDir,
                            const FileAccess& access, Scene& scene, ErrorList& errors) {
  scene.materials.assign(1, Material{});
  scene.materialNames.assign(1, "default");
  MaterialTable table{{{"default", 0}}};
  if (!section) return table;
  std::vector<std::pair<std::string, JsonValue>> members;
  if (!errors.attempt([&] { members = section->members(); })) {
    table.complete = false;
    return table;
  }
  MaterialImages images{*access.scene, sceneDir, scene.images};
  for (const auto& [name, entry] : members) {
    Material material;
    errors.attempt([&, &entry = entry] { material = readMaterial(entry, images); });
    if (name == "default") {
      scene.materials[0] = material;
      continue;
    }
    table.index.emplace(name, static_cast<uint32_t>(scene.materials.size()));
    scene.materials.push_back(material);
    scene.materialNames.push_back(name);
  }
  return table;
}

// Each light on its own: one with an error is left out, and the others are still checked.
void readLights(const JsonValue& section, Scene& scene, ErrorList& errors) {
  size_t count = 0;
  if (!errors.attempt([&] { count = section.arraySize(); })) return;
  for (size_t i = 0; i < count; ++i) errors.attempt([&] { readLight(section.element(i), scene); });
}

uint32_t materialIndex(const JsonValue& object, const MaterialTable& table, const Scene& scene) {
  const auto member = object.find("material");
  if (!member) return 0;
  const std::string name = member->asString();
  if (auto it = table.index.find(name); it != table.index.end()) return it->second;
  if (!table.complete) return 0;  // unreported: the section's own error fails the load
  std::string message = "unknown material " + Json(name).dump();
  if (auto match = closestMatch(name, scene.materialNames))
    message += "; did you mean " + Json(*match).dump() + "?";
  else
    message += " (not defined in \"materials\")";
  member->fail(message);
}

TriangleMesh readTriangles(const JsonValue& object, const glm::dvec3& origin) {
  TriangleMesh mesh;
  mesh.name = object.pointer();
  const JsonValue vertices = object.required("vertices");
  const size_t vertexCount = vertices.arraySize();
  if (vertexCount > UINT32_MAX) vertices.fail("more than 2^32 vertices");
  mesh.positions.reserve(vertexCount);
  for (size_t i = 0; i < vertexCount; ++i)
    mesh.positions.push_back(position(vertices.element(i), origin));

  const JsonValue indices = object.required("indices");
  const size_t triangleCount = indices.arraySize();
  mesh.triangles.reserve(triangleCount);
  for (size_t i = 0; i < triangleCount; ++i) {
    const JsonValue triangle = indices.element(i);
    if (!triangle.json().is_array() || triangle.json().size() != 3)
      triangle.fail("expected an array of 3 vertex indices, got " + triangle.describe());
    glm::uvec3 t;
    for (int k = 0; k < 3; ++k) {
      const JsonValue index = triangle.element(static_cast<size_t>(k));
      const int64_t v = index.asInteger();
      if (v < 0 || static_cast<uint64_t>(v) >= vertexCount)
        index.fail("vertex index " + index.describe() + " out of range (" +
                   std::to_string(vertexCount) + " vertices)");
      t[k] = static_cast<uint32_t>(v);
    }
    mesh.triangles.push_back(t);
  }
  if (const auto uvs = object.find("uvs")) {  // TEXCOORD_0, one per vertex
    if (uvs->arraySize() != vertexCount)
      uvs->fail("expected one [u, v] per vertex (" + std::to_string(vertexCount) + "), got " +
                std::to_string(uvs->arraySize()));
    mesh.texcoords[0].reserve(vertexCount);
    for (size_t i = 0; i < vertexCount; ++i) {
      const JsonValue uv = uvs->element(i);
      if (!uv.json().is_array() || uv.json().size() != 2)
        uv.fail("expected [u, v], got " + uv.describe());
      mesh.texcoords[0].emplace_back(uv.element(0).asFloat(), uv.element(1).asFloat());
    }
  }
  return mesh;
}

// An OBJ file's meshes. With `withMaterials` (the object names no material), its .mtl files are
// read through the scene's files, relative to the OBJ's folder.
ObjModel readMeshFile(const JsonValue& object, const fs::path& sceneDir, const FileAccess& access,
                      bool withMaterials, std::vector<std::string>& warnings) {
  const JsonValue file = object.required("file");
  const std::string given = file.asString();
  if (given.empty()) file.fail("must name an OBJ file, got \"\"");
  const fs::path path = referencedFile(file, sceneDir);
  std::vector<unsigned char> bytes;
  ReadFailure failure = ReadFailure::None;
  if (std::string reason; !access.scene->readInto(sceneDir, given, bytes, failure, reason))
    refuseFile(file, path, failure, reason);
  ObjModel model;
  try {
    const ObjMaterialSource source{*access.scene, path.parent_path()};
    model = parseObjModel(bytes, path.string(), withMaterials ? &source : nullptr, warnings);
  } catch (const InputError& e) {
    file.fail(e.what());  // the OBJ's own message, prefixed with where the scene names it
  }
  for (TriangleMesh& mesh : model.meshes)
    mesh.name = model.meshes.size() == 1 ? given : given + mesh.name.substr(path.string().size());
  return model;
}

// A `mesh` object whose file is glTF: every mesh of the file's scene, placed under the object's
// transform. The file's materials join the scene's, named "<file>:<material>", unless the object
// gives a `material`, which then applies to all of them. All share the object's id.
void readGltfObject(const JsonValue& entry, const MaterialTable& table, const fs::path& sceneDir,
                    const FileAccess& access, const AffineTransform& transform, uint32_t objectId,
                    PlacementCount& gltfPlacements, Scene& scene,
                    std::vector<std::string>& warnings) {
  const JsonValue file = entry.required("file");
  const std::string given = file.asString();
  const bool override = entry.find("material").has_value();
  const uint32_t material = materialIndex(entry, table, scene);
  const fs::path path = referencedFile(file, sceneDir);
  std::string reason;
  if (const ReadFailure failure = access.scene->probe(sceneDir, given, reason);
      failure != ReadFailure::None)
    refuseFile(file, path, failure, reason);
  Scene sub;
  try {
    // placed in our world, in double
    sub = loadGltf(
        path, warnings,
        {.files = access, .root = transform.worldFromObject(), .placements = &gltfPlacements});
  } catch (const InputError& e) {
    file.fail(e.what());
  }
  const auto base = uint32_t(scene.materials.size());
  if (!override) {
    const auto imageBase = int32_t(scene.images.size());
    for (size_t i = 0; i < sub.materials.size(); ++i) {
      Material m = sub.materials[i];
      for (TextureRef* ref : m.textureRefs())
        if (ref->valid()) ref->image += imageBase;
      scene.materials.push_back(m);
      scene.materialNames.push_back(given + ":" + sub.materialNames[i]);
    }
    for (TextureImage& image : sub.images) scene.images.push_back(std::move(image));
  }
  const size_t before = scene.meshes.size();
  std::vector<uint32_t> placed(sub.meshes.size(), ~0u);  // sub's mesh index → ours
  for (size_t i = 0; i < sub.meshes.size(); ++i) {
    TriangleMesh& mesh = sub.meshes[i];
    mesh.material = override ? material : base + mesh.material;
    mesh.objectId = objectId;
    placed[i] = uint32_t(scene.meshes.size());
    scene.meshes.push_back(std::move(mesh));
  }
  // The file's instances, already under the object's transform (loadGltf composed it into every
  // node's world), all with the object's id.
  const auto placementBase = uint32_t(scene.placements.size());
  scene.placements.insert(scene.placements.end(), sub.placements.begin(), sub.placements.end());
  for (MeshInstance inst : sub.instances)
    if (placed[inst.mesh] != ~0u) {
      inst.mesh = placed[inst.mesh];
      inst.objectId = objectId;
      inst.placement += placementBase;
      scene.instances.push_back(inst);
    }
  if (scene.meshes.size() == before)
    warnings.push_back(entry.location() + ": mesh \"" + given + "\" has no triangles; skipped");
}

// Where an object goes: its id (its index in the list), its transform, and the origin that
// world-space values are taken relative to.
struct ObjectPlacement {
  uint32_t objectId;
  bool local;                 // the object has a transform
  glm::dvec3 at;              // the origin for untransformed world-space values (the scene's)
  AffineTransform transform;  // worldFromObject with the re-centring composed in front
};

// World-space values (no transform) are taken relative to the scene's origin as they are read; a
// transform instead gets the re-centring composed in front, in double.
ObjectPlacement placementOf(const JsonValue& entry, uint32_t objectId, const glm::dvec3& origin) {
  const glm::dmat4 worldFromObject = readTransform(entry);
  const bool local = worldFromObject != glm::dmat4(1.0);
  return {objectId, local, local ? glm::dvec3(0.0) : origin,
          AffineTransform(local ? glm::translate(glm::dmat4(1.0), -origin) * worldFromObject
                                : glm::dmat4(1.0))};
}

float radius(const JsonValue& entry, float fallback) {
  const float r = positive(entry, "radius", fallback);
  if (r > kMaxCoordinate) entry.find("radius")->fail("must be at most 1.8e18");
  return r;
}

void readShape(const JsonValue& entry, const glm::dvec3& at, Sphere& s) {
  entry.allowKeys(scene_keys::kSphere);
  s.center = position(entry, "center", s.center, at);
  s.radius = radius(entry, s.radius);
}

void readShape(const JsonValue& entry, const glm::dvec3& at, Cylinder& c) {
  entry.allowKeys(scene_keys::kCylinder);
  c.base = position(entry, "base", c.base, at);
  c.top = position(entry, "top", c.top, at);
  if (c.base == c.top)
    (entry.find("top") ? *entry.find("top") : entry)
        .fail("\"base\" and \"top\" are the same point");
  c.radius = radius(entry, c.radius);
  if (const auto caps = entry.find("caps")) {
    if (!caps->json().is_boolean()) caps->fail("must be true or false, got " + caps->describe());
    c.caps = caps->json().get<bool>();
  }
}

void readShape(const JsonValue& entry, const glm::dvec3& at, Box& b) {
  entry.allowKeys(scene_keys::kBox);
  b.min = position(entry, "min", b.min, at);
  b.max = position(entry, "max", b.max, at);
  if (!(b.min.x < b.max.x && b.min.y < b.max.y && b.min.z < b.max.z))
    (entry.find("max") ? *entry.find("max") : entry)
        .fail("must exceed \"min\" in every coordinate");
}

// An analytic shape keeps its transform and meets rays in object space.
template <class Shape>
void addAnalytic(const JsonValue& entry, const ObjectPlacement& placed, const MaterialTable& table,
                 Scene& scene, std::vector<Shape>& shapes) {
  Shape shape;
  readShape(entry, placed.at, shape);
  shape.material = materialIndex(entry, table, scene);
  shape.objectId = placed.objectId;
  if (!placed.transform.identity()) {
    shape.transform = uint32_t(scene.transforms.size());
    scene.transforms.push_back(placed.transform);
  }
  shapes.push_back(shape);
}

// A plane stays a plane: its transform is baked into its point and normal.
void addPlane(const JsonValue& entry, const ObjectPlacement& placed, const MaterialTable& table,
              Scene& scene) {
  entry.allowKeys(scene_keys::kPlane);
  Plane p;
  p.point = position(entry, "point", p.point, placed.at);
  p.normal = unitVector(entry, "normal", p.normal);
  if (!placed.transform.identity()) {
    const glm::vec3 point(placed.transform.pointToWorld(glm::dvec3(p.point)));
    if (!(glm::all(glm::lessThanEqual(glm::abs(glm::dvec3(point)), glm::dvec3(kMaxCoordinate)))))
      entry.fail("the transform moves the plane's point beyond ±1.8e18");
    p.point = point;
    p.normal = glm::vec3(glm::normalize(placed.transform.normalToWorld(glm::dvec3(p.normal))));
  }
  p.material = materialIndex(entry, table, scene);
  p.objectId = placed.objectId;
  scene.planes.push_back(p);
}

// A mesh baked into the world: its vertices (and normals) moved at load, winding flipped by a
// mirroring transform; `fileSpace`: its vertices are a file's world space, not yet re-centred.
void placeMesh(const JsonValue& entry, const ObjectPlacement& placed, bool fileSpace,
               TriangleMesh mesh, Scene& scene, std::vector<std::string>& warnings) {
  if (fileSpace && !placed.local && scene.origin != glm::dvec3(0.0))
    for (glm::vec3& v : mesh.positions) v = glm::vec3(glm::dvec3(v) - scene.origin);
  mesh.objectId = placed.objectId;
  if (!placed.transform.identity()) {
    for (glm::vec3& v : mesh.positions) v = glm::vec3(placed.transform.pointToWorld(glm::dvec3(v)));
    if (placed.transform.determinant() < 0.0)
      for (glm::uvec3& t : mesh.triangles) std::swap(t.y, t.z);
    for (glm::vec3& n : mesh.normals) {
      const glm::dvec3 w = placed.transform.normalToWorld(glm::dvec3(n));
      const double length = glm::length(w);
      if (!(length > 0.0) || !std::isfinite(length)) {
        mesh.normals.clear();
        warnings.push_back(entry.location() + ": mesh \"" + mesh.name +
                           "\": the transform makes a normal zero or non-finite; geometric "
                           "normals used");
        break;
      }
      n = glm::vec3(w / length);
    }
  }
  removeInvalidTriangles(mesh, warnings);
  if (mesh.triangles.empty()) {
    // Nothing to render; skipping it spares the backend an empty geometry.
    warnings.push_back(entry.location() + ": mesh \"" + mesh.name + "\" has no triangles; skipped");
    return;
  }
  scene.meshes.push_back(std::move(mesh));
}

// Inline triangles or an OBJ file, baked (placeMesh). An OBJ's .mtl materials apply when the
// object names none. A glTF file keeps its own node tree under the object's transform.
void addMesh(const JsonValue& entry, bool inlineTriangles, const ObjectPlacement& placed,
             const MaterialTable& table, const fs::path& sceneDir, const FileAccess& access,
             PlacementCount& gltfPlacements, Scene& scene, std::vector<std::string>& warnings) {
  entry.allowKeys(inlineTriangles ? std::span<const std::string_view>(scene_keys::kTriangles)
                                  : std::span<const std::string_view>(scene_keys::kMesh));
  if (!inlineTriangles && isGltfPath(entry.required("file").asString())) {
    readGltfObject(entry, table, sceneDir, access,
                   placed.local ? placed.transform
                                : AffineTransform(glm::translate(glm::dmat4(1.0), -scene.origin)),
                   placed.objectId, gltfPlacements, scene, warnings);
    return;
  }
  const uint32_t material = materialIndex(entry, table, scene);
  if (inlineTriangles) {
    TriangleMesh mesh = readTriangles(entry, placed.at);
    mesh.material = material;
    placeMesh(entry, placed, false, std::move(mesh), scene, warnings);
    return;
  }
  const bool named = entry.find("material").has_value();
  ObjModel model = readMeshFile(entry, sceneDir, access, !named, warnings);
  const std::string given = entry.required("file").asString();
  std::vector<TriangleMesh> meshes = adoptObjModel(model, given, material, scene);
  if (meshes.empty())
    warnings.push_back(entry.location() + ": mesh \"" + given + "\" has no triangles; skipped");
  for (TriangleMesh& mesh : meshes)
    placeMesh(entry, placed, true, std::move(mesh), scene, warnings);
}

void readObject(const JsonValue& entry, uint32_t objectId, const MaterialTable& table,
                const fs::path& sceneDir, const FileAccess& access, PlacementCount& gltfPlacements,
                Scene& scene, std::vector<std::string>& warnings) {
  const std::string type = typeOf(entry, scene_keys::kObjectTypes, "object");
  const ObjectPlacement placed = placementOf(entry, objectId, scene.origin);
  if (type == "sphere")
    addAnalytic(entry, placed, table, scene, scene.spheres);
  else if (type == "cylinder")
    addAnalytic(entry, placed, table, scene, scene.cylinders);
  else if (type == "box")
    addAnalytic(entry, placed, table, scene, scene.boxes);
  else if (type == "plane")
    addPlane(entry, placed, table, scene);
  else
    addMesh(entry, type == "triangles", placed, table, sceneDir, access, gltfPlacements, scene,
            warnings);
}

// Each object on its own: an error in one leaves the others to be checked.
void readObjects(const JsonValue& section, const MaterialTable& table, const fs::path& sceneDir,
                 const FileAccess& access, Scene& scene, std::vector<std::string>& warnings,
                 ErrorList& errors) {
  size_t count = 0;
  if (!errors.attempt([&] {
        count = section.arraySize();
        if (count > UINT32_MAX) section.fail("more than 2^32 objects");
      }))
    return;
  PlacementCount gltfPlacements;  // every glTF object's, against one budget
  for (size_t i = 0; i < count; ++i)
    errors.attempt([&] {
      readObject(section.element(i), uint32_t(i), table, sceneDir, access, gltfPlacements, scene,
                 warnings);
    });
}

// Every part of the scene that can be checked on its own is, in the order below: a scene with
// several mistakes reports each (ErrorList). A syntax error ends the reading at once. `source`
// names the scene in messages, `sceneDir` is where its files are looked up.
Scene readJsonScene(const std::string& text, const std::string& source, const fs::path& sceneDir,
                    const std::string& name, std::vector<std::string>& warnings,
                    const FileAccess& access) {
  // Every file the scene names is read through one SceneFiles, opened beneath the scene's folder.
  FileAccess files = access;
  if (!files.scene) files.scene = std::make_shared<SceneFiles>(sceneDir, access.allowOutsidePaths);
  std::string overBudget;
  if (!files.scene->charge(text.size(), overBudget)) throw InputError(source + ": " + overBudget);
  const Json document = parseJson(text, source);
  const JsonValue root(document, source, "");
  root.expectObject();  // nothing else can be read from the file otherwise

  ErrorList errors(source);
  errors.attempt([&] { root.allowKeys(scene_keys::kTop); });
  Scene scene;
  scene.name = name;
  errors.attempt([&] { scene.origin = recentreOrigin(root); });
  if (const auto image = root.find("image"))
    errors.attempt([&] { readImage(*image, scene.image); });
  if (const auto camera = root.find("camera"))
    errors.attempt([&] { readCamera(*camera, scene.camera, scene.origin, scene.image); });
  if (const auto render = root.find("render"))
    errors.attempt([&] { readRender(*render, scene.render); });
  const MaterialTable materials =
      readMaterials(root.find("materials"), sceneDir, files, scene, errors);
  if (const auto lights = root.find("lights")) readLights(*lights, scene, errors);
  if (const auto objects = root.find("objects"))
    readObjects(*objects, materials, sceneDir, files, scene, warnings, errors);
  errors.throwIfAny();
  return scene;
}

Scene loadJsonScene(const fs::path& file, std::vector<std::string>& warnings,
                    const FileAccess& access) {
  return readJsonScene(readFile(file), file.string(), file.parent_path(), file.stem().string(),
                       warnings, access);
}

}  // namespace

Scene loadScene(const fs::path& file, std::vector<std::string>& warnings,
                const FileAccess& access) {
  const TexelBudgetScope texels(access.maxTexels);  // one budget for all the scene's images
  const ReadFileLog log;
  Scene scene;
  switch (sceneFileKind(file)) {
    case SceneFileKind::Gltf: scene = loadGltf(file, warnings, {.files = access}); break;
    case SceneFileKind::Obj: scene = loadObjScene(file, warnings, access); break;
    case SceneFileKind::Json: scene = loadJsonScene(file, warnings, access); break;
  }
  scene.inputFiles = log.files();
  return scene;
}

Scene loadSceneText(const std::string& text, const std::string& source, const fs::path& sceneDir,
                    std::vector<std::string>& warnings, const FileAccess& access) {
  const TexelBudgetScope texels(access.maxTexels);
  const ReadFileLog log;
  Scene scene = readJsonScene(text, source, sceneDir, source, warnings, access);
  scene.inputFiles = log.files();
  return scene;
}

}  // namespace rt
