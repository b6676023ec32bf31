// The scene description: plain data, filled by loaders, read by the backends and the integrator.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "affine_transform.h"
#include "color.h"
#include "enum_names.h"
#include "fresnel.h"
#include "instance_placement.h"
#include "padded_vec3_array.h"
#include "texture.h"

namespace rt {

struct Checker {
  Color color{0.0f};  // the second diffuse colour
  float size = 1.0f;  // cell size
};

// How a surface's coverage α (factor × texture alpha) is used: glTF's alphaMode.
enum class AlphaMode : uint8_t {
  Opaque,  // α ignored
  Mask,    // a cut-out: hits where α < alphaCutoff do not count, for any ray
  Blend,   // see-through in proportion: k_t = 1 − α·(1 − t), the other terms scaled by α
};

struct Material {
  Color diffuse{0.8f};           // k_d
  std::optional<Color> ambient;  // k_a; the (checkered) k_d when absent
  Color specular{0.0f};          // k_s
  float shininess = 32.0f;       // n
  Color emission{0.0f};          // k_e
  Color reflect{0.0f};           // k_r
  Color transmit{0.0f};          // k_t
  float ior = 1.5f;
  shade::FresnelModel fresnel = shade::FresnelModel::None;  // None: constant k_r, k_t (classic)
  std::optional<Checker> checker;
  // Textures (glTF): the base colour multiplies k_d and k_r (its alpha multiplies `alpha`), the
  // emissive texture multiplies k_e.
  TextureRef diffuseTexture;
  TextureRef emissionTexture;
  // glTF's normal texture (tangent space, linear): bends the shading normal, its x and y by
  // normalScale (render/normal_mapping.h).
  TextureRef normalTexture;
  float normalScale = 1.0f;
  // glTF's occlusion texture (R, linear): k_a × (1 + occlusionStrength · (R − 1)).
  TextureRef occlusionTexture;
  float occlusionStrength = 1.0f;
  // glTF's metallic-roughness texture (B metal, G roughness, linear) and the factors it scales:
  // k_d, k_s, k_r and n then follow the material rule per hit (docs/scene-format.md).
  TextureRef metallicRoughnessTexture;
  Color baseColorFactor{1.0f};
  float metallicFactor = 1.0f, roughnessFactor = 1.0f, transmissionFactor = 0.0f;
  AlphaMode alphaMode = AlphaMode::Opaque;
  float alpha = 1.0f;  // the coverage factor; per hit × the base texture's alpha
  float alphaCutoff = 0.5f;
  bool unlit = false;  // glTF's KHR_materials_unlit: k_e (its texture too) is tinted by COLOR_0
  // Beer–Lambert absorption inside a translucent object (glTF's KHR_materials_volume, POV-Ray's
  // fade_color and fade_distance): over a distance d inside, light keeps
  // attenuationColor^(d / attenuationDistance) per channel (scene/absorption.h).
  Color attenuationColor{1.0f};                                        // each channel in [0, 1]
  float attenuationDistance = std::numeric_limits<float>::infinity();  // > 0; ∞: no absorption

  bool translucent() const {
    return transmit.x > 0.0f || transmit.y > 0.0f || transmit.z > 0.0f ||
           alphaMode == AlphaMode::Blend;
  }
  bool cutout() const { return alphaMode == AlphaMode::Mask; }
  // Only a translucent object has an inside that rays cross; the distance test comes first, so
  // that a material without absorption costs one well-predicted branch.
  bool absorbs() const {
    return attenuationDistance < std::numeric_limits<float>::infinity() && translucent();
  }
  // Every texture reference, the sRGB colour ones first (the first kColourTextures): for code that
  // must treat them all alike, such as a loader moving their image indices.
  static constexpr size_t kColourTextures = 2;
  std::array<TextureRef*, 5> textureRefs() {
    return {&diffuseTexture, &emissionTexture, &normalTexture, &occlusionTexture,
            &metallicRoughnessTexture};
  }
  bool textured() const {
    return diffuseTexture.valid() || emissionTexture.valid() || normalTexture.valid() ||
           occlusionTexture.valid() || metallicRoughnessTexture.valid();
  }
};

struct PointLight {
  glm::vec3 position{0.0f};
  Color intensity{1.0f};           // colour × intensity
  glm::vec3 attenuation{1, 0, 0};  // a, b, c of 1 / (a + b·d + c·d²)
  float range = 0.0f;     // > 0: × clamp(1 − (d/range)⁴, 0, 1), glTF's window; 0: none
  bool clampNear = true;  // min(1, ·) on the attenuation (the classic form); glTF: false
};

// A point light limited to a cone (glTF's spot): full inside the inner angle, none outside the
// outer, and between them the spec's smooth falloff, the square of the linear ramp in cos θ.
struct SpotLight {
  PointLight point;
  glm::vec3 direction{0, -1, 0};  // unit; the cone's axis, the way the light shines
  float cosInner = 1.0f;          // cos of the inner half-angle
  float cosOuter = 0.7071068f;    // cos of the outer half-angle (π/4 by default), < cosInner
};

struct DirectionalLight {
  glm::vec3 direction{0, -1, 0};  // unit; the direction the light travels
  Color intensity{1.0f};
};

using Light = std::variant<PointLight, DirectionalLight, SpotLight>;

enum class Projection { Perspective, Orthographic };
inline constexpr EnumName<Projection> kProjectionNames[] = {
    {"perspective", Projection::Perspective}, {"orthographic", Projection::Orthographic}};

struct Camera {
  glm::vec3 from{0, 0, 5};
  glm::vec3 to{0, 0, 0};
  glm::vec3 up{0, 1, 0};
  float fovY = 45.0f;  // degrees, vertical (perspective)
  Projection projection = Projection::Perspective;
  float orthoHeight = 2.0f;  // orthographic: the view's full height in scene units (glTF: 2·ymag)
};

enum class SpecularModel { Phong, Blinn };
inline constexpr EnumName<SpecularModel> kSpecularModelNames[] = {{"phong", SpecularModel::Phong},
                                                                  {"blinn", SpecularModel::Blinn}};

enum class Antialiasing { Stratified, Adaptive };
inline constexpr EnumName<Antialiasing> kAntialiasingNames[] = {
    {"stratified", Antialiasing::Stratified}, {"adaptive", Antialiasing::Adaptive}};

inline constexpr EnumName<shade::FresnelModel> kFresnelModelNames[] = {
    {"none", shade::FresnelModel::None},
    {"exact", shade::FresnelModel::Exact},
    {"schlick", shade::FresnelModel::Schlick}};

// recursion is on the stack: bounded, far past any useful depth
inline constexpr int kMaxDepth = 256;
inline constexpr int kMaxSpp = 4096;
inline constexpr int kMaxAaDepth = 6;  // at most (2^6 + 1)² = 4225 samples in one pixel
// render.ray_budget: the rays one camera ray may cost in all (render/ray_budget.h). The default
// cuts no ray in scenes/ or the shared models (4096 is the least that does not, in every
// antialiasing mode); the limit keeps the split's integer arithmetic exact.
inline constexpr int kDefaultRayBudget = 8192;
inline constexpr int kMaxRayBudget = 1 << 30;

// How spawned rays leave their surface: the error-bound offset (the default), or the two common
// alternatives the stability suite measures against it.
enum class RayOffset { ErrorBound, Epsilon, Ulp256 };
inline constexpr EnumName<RayOffset> kRayOffsetNames[] = {{"error-bound", RayOffset::ErrorBound},
                                                          {"epsilon", RayOffset::Epsilon},
                                                          {"ulp256", RayOffset::Ulp256}};

// How texture lookups and checkers are filtered (render.texture_filter, rt render
// --texture-filter): by each sampler's own filters, with footprints from ray differentials (the
// default); the same with mipmaps forced on samplers that ask for none; or no footprints at all
// (every lookup bilinear on level 0, checkers point-sampled: aliasing, as renders before filtering
// were).
enum class TextureFiltering : uint8_t { Sampler, Mipmap, Off };
inline constexpr EnumName<TextureFiltering> kTextureFilteringNames[] = {
    {"sampler", TextureFiltering::Sampler},
    {"mipmap", TextureFiltering::Mipmap},
    {"off", TextureFiltering::Off}};

// The image: the JSON scene's `image` section (`rt render` overrides each).
struct ImageSettings {
  int width = 640;
  int height = 480;
  Antialiasing aa = Antialiasing::Stratified;
  int spp = 1;  // stratified: samples per pixel; 1 is the pixel centre
  // adaptive: split when corners differ by more (|ΔR|+|ΔG|+|ΔB|, display values)
  float aaThreshold = 0.3f;
  int aaDepth = 3;  // adaptive: deepest split
};

// Everything the Whitted integrator is set up with: the JSON scene's `render` section and the
// command line's ray-offset choice.
struct WhittedSettings {
  int maxDepth = 8;
  float minWeight = 0.001f;
  int rayBudget = kDefaultRayBudget;  // per camera ray; raised to 1 + the number of lights
  Color ambient{0.0f};                // I_a
  Color background{0.0f};
  SpecularModel specularModel = SpecularModel::Phong;
  RayOffset rayOffset = RayOffset::ErrorBound;
  float rayEpsilon = 1e-4f;  // for RayOffset::Epsilon
  TextureFiltering textureFilter = TextureFiltering::Sampler;
};

// The kinds of surface a hit can lie on. The analytic ones are listed once more, with their
// traits, in geometry/shape_kinds.h (AnalyticShapes), which every dispatch over them reads.
enum class ShapeKind : uint8_t { None, Sphere, Plane, Triangle, Cylinder, Box };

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
  std::string name;                   // for messages: the file or the object's pointer
  PaddedVec3Array positions;          // shared with Embree, hence the padding
  std::vector<glm::uvec3> triangles;  // indices into positions, checked by the loader
  // Optional per-vertex attributes, each empty or as long as positions: unit normals for smooth
  // shading (the geometric normal still decides offsets and sides), and linear RGB colours that
  // multiply k_d (glTF's COLOR_0).
  std::vector<glm::vec3> normals;
  std::vector<Color> colors;
  std::vector<glm::vec2> texcoords[2];  // TEXCOORD_0 and _1, each empty or one per position
  // Tangents for a normal map (xyz unit, w = ±1 the bitangent's sign: B = w · N × T), in the
  // positions' space: glTF's TANGENT per vertex, or generated (MikkTSpace) per face corner, three
  // per triangle. At most one of the two is filled, and only for a normal-mapped material.
  std::vector<glm::vec4> tangents;
  std::vector<glm::vec4> cornerTangents;
  uint32_t material = 0;
  uint32_t objectId = 0;
  // True when the positions are in object space and the mesh is placed only by
  // Scene::instances (never by itself); false for a mesh baked into world space.
  bool instanced = false;
};

// One placement of an instanced mesh: built once, placed by many (the naive backend flattens
// them). Its world is Scene::placements[placement], then its own T·R·S where it has one.
struct MeshInstance {
  uint32_t mesh = 0;       // into Scene::meshes; that mesh has instanced = true
  uint32_t objectId = 0;   // the id of this placement, for AOVs and shadow deduplication
  uint32_t placement = 0;  // into Scene::placements
  bool hasLocal = false;   // EXT_mesh_gpu_instancing: `local` follows the placement
  InstanceTRS local;
};

// Scenes whose camera lies farther than this from the origin in any coordinate (where float's
// spacing passes 2^-17 ≈ 7.6e-6) are re-centred on it at load: JSON scenes and glTF files.
inline constexpr double kRecentreBeyond = 64.0;

// A file by device and inode: the same file under any name or hard link.
struct FileIdentity {
  uint64_t device = 0, inode = 0;
  bool operator==(const FileIdentity&) const = default;
};

struct Scene {
  std::string name;  // the scene file's stem
  // Every file read to make it (scene, meshes, buffers, images): no output may replace one.
  std::vector<FileIdentity> inputFiles;
  // Where this scene's coordinate origin lies in the file's world: positions are stored relative
  // to it. Scenes whose camera is far out are re-centred near the camera at load (in double,
  // before rounding to float); world-space checker patterns add it back.
  glm::dvec3 origin{0.0};
  ImageSettings image;
  WhittedSettings render;
  Camera camera;
  std::vector<Material> materials;  // never empty: [0] is the default material
  std::vector<std::string> materialNames;
  std::vector<Light> lights;
  std::vector<Sphere> spheres;
  std::vector<Cylinder> cylinders;
  std::vector<Box> boxes;
  std::vector<Plane> planes;
  std::vector<AffineTransform> transforms;  // of analytic shapes; meshes and planes are baked
  std::vector<TriangleMesh> meshes;
  std::vector<MeshInstance> instances;
  // The worlds instances are placed under: one per glTF node or JSON object, shared by the
  // instances it places.
  std::vector<AffineTransform> placements;
  std::vector<TextureImage> images;  // decoded textures, indexed by TextureRef::image

  // Triangles as placed in the world: an instanced mesh counts once per instance.
  size_t triangleCount() const {
    size_t n = 0;
    for (const auto& m : meshes)
      if (!m.instanced) n += m.triangles.size();
    for (const auto& i : instances) n += meshes[i.mesh].triangles.size();
    return n;
  }
  // Instance i's worldFromObject, composed in double (no inverse).
  glm::dmat4 instanceWorld(const MeshInstance& i) const {
    const glm::dmat4& base = placements[i.placement].worldFromObject();
    return i.hasLocal ? base * trsMatrix(i.local) : base;
  }
  // Instance i's transform with its inverses: its placement's, or composed for a GPU instance.
  AffineTransform instanceTransform(const MeshInstance& i) const {
    return i.hasLocal ? AffineTransform(instanceWorld(i)) : placements[i.placement];
  }
  AffineTransform instanceTransform(size_t i) const { return instanceTransform(instances[i]); }
  // Places `mesh` under a placement of its own; returns the instance's index.
  size_t addInstance(uint32_t mesh, const AffineTransform& worldFromObject, uint32_t objectId) {
    placements.push_back(worldFromObject);
    instances.push_back({mesh, objectId, uint32_t(placements.size() - 1)});
    return instances.size() - 1;
  }

  // Triangles stored: an instanced mesh counts once.
  size_t storedTriangleCount() const {
    size_t n = 0;
    for (const auto& m : meshes) n += m.triangles.size();
    return n;
  }
};

}  // namespace rt
