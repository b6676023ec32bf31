// Scenes built in tests as the JSON loader builds them: materials by name (index 0 is "default"),
// each object's id its index in the object list, in the order the objects are added.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include <glm/geometric.hpp>

#include "scene.h"

namespace rt::test {

// A material by its name (looked up when used) or by its index (checked when used).
struct MaterialRef {
  MaterialRef(const char* name) : name(name) {}
  MaterialRef(std::string name) : name(std::move(name)) {}
  MaterialRef(uint32_t index) : index(index) {}
  // a literal 0 is neither ambiguous nor a null name
  MaterialRef(int index) : index(uint32_t(index)) {}
  std::string name;
  uint32_t index = ~0u;
};

class SceneBuilder {
 public:
  SceneBuilder() {
    scene_.materials = {Material{}};
    scene_.materialNames = {"default"};
  }
  SceneBuilder(int width, int height) : SceneBuilder() {
    scene_.image.width = width;
    scene_.image.height = height;
  }

  ImageSettings& image() { return scene_.image; }
  WhittedSettings& render() { return scene_.render; }
  Camera& camera() { return scene_.camera; }

  // Adds the material under `name` and returns its index; "default" replaces material 0, as a
  // scene file's own "default" does. A name given twice is an error.
  uint32_t material(const std::string& name, const Material& m) {
    if (name == "default") {
      scene_.materials[0] = m;
      return 0;
    }
    for (const std::string& existing : scene_.materialNames)
      if (existing == name)
        throw std::invalid_argument("SceneBuilder: material \"" + name + "\" given twice");
    scene_.materials.push_back(m);
    scene_.materialNames.push_back(name);
    return uint32_t(scene_.materials.size() - 1);
  }
  Material& material(const MaterialRef& ref) { return scene_.materials[resolve(ref)]; }
  uint32_t materialIndex(const MaterialRef& ref) const { return resolve(ref); }

  // Analytic shapes, with an optional object-to-world placement; each returns its object id.
  uint32_t sphere(glm::vec3 center, float radius, const MaterialRef& m = "default",
                  const std::optional<AffineTransform>& worldFromObject = std::nullopt) {
    scene_.spheres.push_back({center, radius, resolve(m), nextId_, placed(worldFromObject)});
    return nextId_++;
  }
  uint32_t cylinder(glm::vec3 base, glm::vec3 top, float radius, bool caps,
                    const MaterialRef& m = "default",
                    const std::optional<AffineTransform>& worldFromObject = std::nullopt) {
    scene_.cylinders.push_back(
        {base, top, radius, caps, resolve(m), nextId_, placed(worldFromObject)});
    return nextId_++;
  }
  uint32_t box(glm::vec3 min, glm::vec3 max, const MaterialRef& m = "default",
               const std::optional<AffineTransform>& worldFromObject = std::nullopt) {
    scene_.boxes.push_back({min, max, resolve(m), nextId_, placed(worldFromObject)});
    return nextId_++;
  }
  // The normal is normalised, as the loader does.
  uint32_t plane(glm::vec3 point, glm::vec3 normal, const MaterialRef& m = "default") {
    scene_.planes.push_back({point, glm::normalize(normal), resolve(m), nextId_});
    return nextId_++;
  }
  // A mesh in world space (baked); its object id.
  uint32_t mesh(TriangleMesh mesh, const MaterialRef& m = "default") {
    mesh.material = resolve(m);
    mesh.objectId = nextId_;
    mesh.instanced = false;
    scene_.meshes.push_back(std::move(mesh));
    return nextId_++;
  }
  // A mesh in object space, placed only by instances: not an object itself. Its index in meshes.
  uint32_t instancedMesh(TriangleMesh mesh, const MaterialRef& m = "default") {
    mesh.material = resolve(m);
    mesh.objectId = ~0u;  // build() gives it its first instance's id, as the glTF loader does
    mesh.instanced = true;
    scene_.meshes.push_back(std::move(mesh));
    return uint32_t(scene_.meshes.size() - 1);
  }
  // One placement of an instanced mesh: a new object, or another placement of object `objectId`
  // (already given), as one glTF file placed by one JSON object is. Its object id.
  uint32_t instance(uint32_t mesh, const AffineTransform& worldFromObject,
                    std::optional<uint32_t> objectId = std::nullopt) {
    if (mesh >= scene_.meshes.size() || !scene_.meshes[mesh].instanced)
      throw std::invalid_argument("SceneBuilder: mesh " + std::to_string(mesh) +
                                  " is not an instanced mesh");
    if (objectId && *objectId >= nextId_)
      throw std::invalid_argument("SceneBuilder: object " + std::to_string(*objectId) +
                                  " not added yet");
    const uint32_t id = objectId ? *objectId : nextId_++;
    scene_.addInstance(mesh, worldFromObject, id);
    return id;
  }

  SceneBuilder& light(const Light& l) {
    scene_.lights.push_back(l);
    return *this;
  }

  Scene build() const {
    Scene s = scene_;
    for (const MeshInstance& i : s.instances)
      if (s.meshes[i.mesh].objectId == ~0u) s.meshes[i.mesh].objectId = i.objectId;
    return s;
  }

 private:
  uint32_t resolve(const MaterialRef& ref) const {
    if (ref.index != ~0u) {
      if (ref.index >= scene_.materials.size())
        throw std::invalid_argument("SceneBuilder: no material " + std::to_string(ref.index));
      return ref.index;
    }
    for (size_t i = 0; i < scene_.materialNames.size(); ++i)
      if (scene_.materialNames[i] == ref.name) return uint32_t(i);
    throw std::invalid_argument("SceneBuilder: no material \"" + ref.name + "\"");
  }
  uint32_t placed(const std::optional<AffineTransform>& worldFromObject) {
    if (!worldFromObject) return kNoTransform;
    scene_.transforms.push_back(*worldFromObject);
    return uint32_t(scene_.transforms.size() - 1);
  }

  Scene scene_;
  uint32_t nextId_ = 0;
};

// A height field of 2·n² triangles over [−1.5, 1.5]² at y = height + gentle bumps, every edge
// shared.
inline TriangleMesh bumpyGrid(int n, float height = -0.5f) {
  TriangleMesh m;
  m.name = "grid";
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const float x = -1.5f + 3.0f * float(i) / float(n), z = -1.5f + 3.0f * float(j) / float(n);
      m.positions.push_back(
          glm::vec3(x, height + 0.2f * std::sin(3.0f * x) * std::cos(2.0f * z), z));
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const unsigned a = unsigned(j * (n + 1) + i), b = a + 1, c = a + unsigned(n + 1), d = c + 1;
      m.triangles.push_back({a, c, b});
      m.triangles.push_back({b, c, d});
    }
  // Embree's 16-byte loads read one float past the end
  m.positions.reserve(m.positions.size() + 1);
  return m;
}

}  // namespace rt::test
