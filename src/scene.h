// The scene description: plain data, filled by loaders, read by the backends and the integrator.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <glm/vec3.hpp>

#include "affine_transform.h"
#include "fresnel.h"
#include "padded_vec3_array.h"

namespace rt {

using Color = glm::vec3;  // linear RGB, never clamped before output

struct Checker {
  Color color{0.0f};  // the second diffuse colour
  float size = 1.0f;  // cell size
};

struct Material {
  Color diffuse{0.8f};                  // k_d
  std::optional<Color> ambient;         // k_a; the (checkered) k_d when absent
  Color specular{0.0f};                 // k_s
  float shininess = 32.0f;              // n
  Color emission{0.0f};                 // k_e
  Color reflect{0.0f};                  // k_r
  Color transmit{0.0f};                 // k_t
  float ior = 1.5f;
  shade::FresnelModel fresnel = shade::FresnelModel::None;  // None: constant k_r, k_t (classic)
  std::optional<Checker> checker;

  bool translucent() const { return transmit.x > 0.0f || transmit.y > 0.0f || transmit.z > 0.0f; }
};

struct PointLight {
  glm::vec3 position{0.0f};
  Color intensity{1.0f};           // colour × intensity
  glm::vec3 attenuation{1, 0, 0};  // a, b, c of 1 / (a + b·d + c·d²)
};

struct DirectionalLight {
  glm::vec3 direction{0, -1, 0};  // unit; the direction the light travels
  Color intensity{1.0f};
};

using Light = std::variant<PointLight, DirectionalLight>;

struct Camera {
  glm::vec3 from{0, 0, 5};
  glm::vec3 to{0, 0, 0};
  glm::vec3 up{0, 1, 0};
  float fovY = 45.0f;  // degrees, vertical
};

enum class SpecularModel { Phong, Blinn };

enum class Antialiasing { Stratified, Adaptive };

inline constexpr int kMaxDepth = 256;  // recursion is on the stack: bounded, far past any useful depth
inline constexpr int kMaxSpp = 4096;
inline constexpr int kMaxAaDepth = 6;  // at most (2^6 + 1)² = 4225 samples in one pixel

struct RenderSettings {
  int width = 640;
  int height = 480;
  int maxDepth = 8;
  float minWeight = 0.001f;
  Color ambient{0.0f};     // I_a
  Color background{0.0f};
  SpecularModel specularModel = SpecularModel::Phong;
  Antialiasing aa = Antialiasing::Stratified;
  int spp = 1;               // stratified: samples per pixel; 1 is the pixel centre
  float aaThreshold = 0.3f;  // adaptive: split when corners differ by more (|ΔR|+|ΔG|+|ΔB|, display values)
  int aaDepth = 3;           // adaptive: deepest split
};

// Every shape carries objectId, its index in the scene file's object list: the one stable id
// by which hits are deduplicated and shadow factors ordered. Analytic shapes are defined in
// object space; `transform` indexes Scene::transforms, or is kNoTransform for the identity.
inline constexpr uint32_t kNoTransform = ~0u;

struct Sphere {
  glm::vec3 center{0.0f};
  float radius = 1.0f;
  uint32_t material = 0;
  uint32_t objectId = 0;
  uint32_t transform = kNoTransform;
};

struct Cylinder {
  glm::vec3 base{0, -1, 0};
  glm::vec3 top{0, 1, 0};
  float radius = 1.0f;
  bool caps = true;  // closed by two discs; an open tube when false
  uint32_t material = 0;
  uint32_t objectId = 0;
  uint32_t transform = kNoTransform;
};

struct Box {
  glm::vec3 min{-1.0f};
  glm::vec3 max{1.0f};
  uint32_t material = 0;
  uint32_t objectId = 0;
  uint32_t transform = kNoTransform;
};

struct Plane {
  glm::vec3 point{0.0f};
  glm::vec3 normal{0, 1, 0};  // unit
  uint32_t material = 0;
  uint32_t objectId = 0;
};

struct TriangleMesh {
  std::string name;                  // for messages: the file or the object's pointer
  PaddedVec3Array positions;          // shared with Embree, hence the padding
  std::vector<glm::uvec3> triangles;  // indices into positions, checked by the loader
  // Optional per-vertex attributes, each empty or as long as positions: unit normals for smooth
  // shading (the geometric normal still decides offsets and sides), and linear RGB colours that
  // multiply k_d (glTF's COLOR_0).
  std::vector<glm::vec3> normals;
  std::vector<Color> colors;
  uint32_t material = 0;
  uint32_t objectId = 0;
};

struct Scene {
  std::string name;  // the scene file's stem
  RenderSettings render;
  Camera camera;
  std::vector<Material> materials;        // never empty: [0] is the default material
  std::vector<std::string> materialNames;
  std::vector<Light> lights;
  std::vector<Sphere> spheres;
  std::vector<Cylinder> cylinders;
  std::vector<Box> boxes;
  std::vector<Plane> planes;
  std::vector<AffineTransform> transforms;  // of analytic shapes; meshes and planes are baked
  std::vector<TriangleMesh> meshes;

  size_t triangleCount() const {
    size_t n = 0;
    for (const auto& m : meshes) n += m.triangles.size();
    return n;
  }
};

}  // namespace rt
