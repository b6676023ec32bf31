// Scene files, OBJ meshes and triangle validation: values, defaults, and one test per bad input.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <string>
#include <variant>
#include <vector>

#include "input_error.h"
#include "mesh_validation.h"
#include "obj_loader.h"
#include "scene_builder.h"
#include "scene_loader.h"

namespace fs = std::filesystem;
using namespace rt;

namespace {

#define EXPECT_CONTAINS(haystack, needle)                          \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) \
      << "expected to find: " << (needle) << "\n                in: " << (haystack)

void expectVec3(const glm::vec3& actual, const glm::vec3& expected) {
  EXPECT_FLOAT_EQ(actual.x, expected.x);
  EXPECT_FLOAT_EQ(actual.y, expected.y);
  EXPECT_FLOAT_EQ(actual.z, expected.z);
}

// A fresh directory per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "_" + info->name();
    for (char& c : name)
      if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    path_ =
        fs::temp_directory_path() / ("rt_scene_loader_" + std::to_string(::getpid()) + "_" + name);
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path file = path_ / name;
    fs::create_directories(file.parent_path());
    std::ofstream out(file, std::ios::binary);
    out << text;
    return file;
  }

 private:
  fs::path path_;
};

class SceneLoaderTest : public ::testing::Test {
 protected:
  Scene load(const std::string& json) { return loadScene(dir.write("scene.json", json), warnings); }

  // The InputError message of loading `json`; fails the test when nothing is thrown.
  std::string error(const std::string& json) {
    try {
      load(json);
    } catch (const InputError& e) {
      return e.what();
    }
    ADD_FAILURE() << "no InputError for: " << json;
    return "";
  }

  TempDir dir;
  std::vector<std::string> warnings;
};

// ---------------------------------------------------------------- values and defaults

TEST_F(SceneLoaderTest, FullSceneParsesEveryKey) {
  dir.write("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const Scene scene = load(R"({
    "image": {"width": 320, "height": 200},
    "camera": {"from": [1, 2, 3], "to": [0, 1, 0], "up": [0, 0, 2], "fov_y": 60},
    "render": {"max_depth": 3, "min_weight": 0.01, "ray_budget": 100, "ambient": [0.1, 0.1, 0.1],
               "background": [0.2, 0.3, 0.4], "specular_model": "blinn"},
    "materials": {
      "red": {"diffuse": [1, 0, 0], "ambient": [0.5, 0, 0], "specular": [1, 1, 1],
              "shininess": 50, "emission": [0, 0, 0.5], "reflect": [0.1, 0.2, 0.3],
              "transmit": [0, 0, 0], "ior": 1.33, "checker": {"color": [0, 0, 1], "size": 0.5}},
      "glass": {"transmit": [0.9, 0.9, 0.9], "ior": 1.5}
    },
    "lights": [
      {"type": "point", "position": [0, 10, 0], "color": [1, 0.5, 0.25], "intensity": 4,
       "attenuation": [1, 0.1, 0.01]},
      {"type": "directional", "direction": [0, -2, 0], "color": [1, 1, 1], "intensity": 0.5},
      {"type": "point", "position": [1, 1, 1]}
    ],
    "objects": [
      {"type": "sphere", "center": [0, 1, 0], "radius": 2, "material": "red"},
      {"type": "plane", "point": [0, -1, 0], "normal": [0, 3, 0], "material": "glass"},
      {"type": "triangles", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "indices": [[0, 1, 2]]},
      {"type": "mesh", "file": "tri.obj", "material": "default"},
      {"type": "sphere"}
    ]
  })");
  EXPECT_EQ(scene.name, "scene");
  EXPECT_EQ(scene.image.width, 320);
  EXPECT_EQ(scene.image.height, 200);
  expectVec3(scene.camera.from, {1, 2, 3});
  expectVec3(scene.camera.to, {0, 1, 0});
  expectVec3(scene.camera.up, {0, 0, 2});
  EXPECT_FLOAT_EQ(scene.camera.fovY, 60.0f);
  EXPECT_EQ(scene.render.maxDepth, 3);
  EXPECT_FLOAT_EQ(scene.render.minWeight, 0.01f);
  EXPECT_EQ(scene.render.rayBudget, 100);
  expectVec3(scene.render.ambient, glm::vec3(0.1f));
  expectVec3(scene.render.background, {0.2f, 0.3f, 0.4f});
  EXPECT_EQ(scene.render.specularModel, SpecularModel::Blinn);

  ASSERT_EQ(scene.materials.size(), 3u);
  EXPECT_EQ(scene.materialNames, (std::vector<std::string>{"default", "red", "glass"}));
  const Material& red = scene.materials[1];
  expectVec3(red.diffuse, {1, 0, 0});
  ASSERT_TRUE(red.ambient.has_value());
  expectVec3(*red.ambient, {0.5f, 0, 0});
  expectVec3(red.specular, {1, 1, 1});
  EXPECT_FLOAT_EQ(red.shininess, 50.0f);
  expectVec3(red.emission, {0, 0, 0.5f});
  expectVec3(red.reflect, {0.1f, 0.2f, 0.3f});
  EXPECT_FLOAT_EQ(red.ior, 1.33f);
  ASSERT_TRUE(red.checker.has_value());
  expectVec3(red.checker->color, {0, 0, 1});
  EXPECT_FLOAT_EQ(red.checker->size, 0.5f);
  const Material& glass = scene.materials[2];
  expectVec3(glass.transmit, glm::vec3(0.9f));
  expectVec3(glass.diffuse, glm::vec3(0.8f));  // default where omitted
  EXPECT_FALSE(glass.ambient.has_value());
  EXPECT_FALSE(glass.checker.has_value());
  EXPECT_FLOAT_EQ(glass.shininess, 32.0f);

  ASSERT_EQ(scene.lights.size(), 3u);
  const auto* point = std::get_if<PointLight>(&scene.lights[0]);
  ASSERT_NE(point, nullptr);
  expectVec3(point->position, {0, 10, 0});
  expectVec3(point->intensity, {4, 2, 1});  // colour × intensity
  expectVec3(point->attenuation, {1, 0.1f, 0.01f});
  const auto* sun = std::get_if<DirectionalLight>(&scene.lights[1]);
  ASSERT_NE(sun, nullptr);
  expectVec3(sun->direction, {0, -1, 0});  // normalised
  expectVec3(sun->intensity, glm::vec3(0.5f));
  const auto* plain = std::get_if<PointLight>(&scene.lights[2]);
  ASSERT_NE(plain, nullptr);
  expectVec3(plain->intensity, glm::vec3(1.0f));
  expectVec3(plain->attenuation, {1, 0, 0});

  ASSERT_EQ(scene.spheres.size(), 2u);
  expectVec3(scene.spheres[0].center, {0, 1, 0});
  EXPECT_FLOAT_EQ(scene.spheres[0].radius, 2.0f);
  EXPECT_EQ(scene.spheres[0].material, 1u);
  EXPECT_EQ(scene.spheres[0].objectId, 0u);
  EXPECT_FLOAT_EQ(scene.spheres[1].radius, 1.0f);
  EXPECT_EQ(scene.spheres[1].material, 0u);
  EXPECT_EQ(scene.spheres[1].objectId, 4u);
  ASSERT_EQ(scene.planes.size(), 1u);
  expectVec3(scene.planes[0].normal, {0, 1, 0});
  EXPECT_EQ(scene.planes[0].material, 2u);
  EXPECT_EQ(scene.planes[0].objectId, 1u);
  ASSERT_EQ(scene.meshes.size(), 2u);
  EXPECT_EQ(scene.meshes[0].name, "/objects/2");
  EXPECT_EQ(scene.meshes[0].objectId, 2u);
  EXPECT_EQ(scene.meshes[0].triangles.size(), 1u);
  EXPECT_EQ(scene.meshes[1].name, "tri.obj");
  EXPECT_EQ(scene.meshes[1].objectId, 3u);
  EXPECT_EQ(scene.meshes[1].material, 0u);
  EXPECT_EQ(scene.meshes[1].positions.size(), 3u);
  EXPECT_EQ(scene.triangleCount(), 2u);
  EXPECT_TRUE(warnings.empty());
}

TEST_F(SceneLoaderTest, EmptyObjectGivesAllDefaults) {
  const Scene scene = load("{}");
  const Scene defaults;
  EXPECT_EQ(scene.image.width, 640);
  EXPECT_EQ(scene.image.height, 480);
  EXPECT_EQ(scene.render.maxDepth, defaults.render.maxDepth);
  EXPECT_FLOAT_EQ(scene.render.minWeight, 0.001f);
  EXPECT_EQ(scene.render.specularModel, SpecularModel::Phong);
  expectVec3(scene.camera.from, {0, 0, 5});
  expectVec3(scene.camera.up, {0, 1, 0});
  EXPECT_FLOAT_EQ(scene.camera.fovY, 45.0f);
  ASSERT_EQ(scene.materials.size(), 1u);
  ASSERT_EQ(scene.materialNames.size(), 1u);
  EXPECT_EQ(scene.materialNames[0], "default");
  expectVec3(scene.materials[0].diffuse, glm::vec3(0.8f));
  EXPECT_TRUE(scene.lights.empty());
  EXPECT_TRUE(scene.spheres.empty());
  EXPECT_TRUE(scene.planes.empty());
  EXPECT_TRUE(scene.meshes.empty());
  EXPECT_TRUE(warnings.empty());
}

TEST_F(SceneLoaderTest, DefaultMaterialInFileReplacesBuiltIn) {
  const Scene scene = load(R"({
    "materials": {"blue": {"diffuse": [0, 0, 1]}, "default": {"diffuse": [0.1, 0.2, 0.3]}},
    "objects": [{"type": "sphere"}, {"type": "sphere", "material": "default"},
                {"type": "sphere", "material": "blue"}]
  })");
  ASSERT_EQ(scene.materials.size(), 2u);
  EXPECT_EQ(scene.materialNames, (std::vector<std::string>{"default", "blue"}));
  expectVec3(scene.materials[0].diffuse, {0.1f, 0.2f, 0.3f});
  expectVec3(scene.materials[1].diffuse, {0, 0, 1});
  ASSERT_EQ(scene.spheres.size(), 3u);
  EXPECT_EQ(scene.spheres[0].material, 0u);
  EXPECT_EQ(scene.spheres[1].material, 0u);
  EXPECT_EQ(scene.spheres[2].material, 1u);
}

TEST_F(SceneLoaderTest, ImageSamplingSettingsHoldTheValuesGiven) {
  // Every value differs from its default, so a key read into the wrong field or not at all shows.
  const ImageSettings defaults;
  const Scene stratified =
      load(R"({"image": {"aa": "stratified", "spp": 9, "aa_depth": 5, "aa_threshold": 0.125}})");
  EXPECT_EQ(stratified.image.aa, Antialiasing::Stratified);
  EXPECT_EQ(stratified.image.spp, 9);
  EXPECT_EQ(stratified.image.aaDepth, 5);
  EXPECT_EQ(stratified.image.aaThreshold, 0.125f);  // exact in binary
  ASSERT_NE(defaults.spp, 9);
  ASSERT_NE(defaults.aaDepth, 5);
  ASSERT_NE(defaults.aaThreshold, 0.125f);
  const Scene adaptive = load(R"({"image": {"aa": "adaptive", "aa_depth": 0, "aa_threshold": 0}})");
  EXPECT_EQ(adaptive.image.aa, Antialiasing::Adaptive);
  EXPECT_EQ(adaptive.image.aaDepth, 0);
  EXPECT_EQ(adaptive.image.aaThreshold, 0.0f);
  EXPECT_EQ(adaptive.image.spp, defaults.spp);
  // The limits are inclusive.
  const Scene limits = load(R"({"image": {"spp": 4096, "aa_depth": 6}})");
  EXPECT_EQ(limits.image.spp, kMaxSpp);
  EXPECT_EQ(limits.image.aaDepth, kMaxAaDepth);
  EXPECT_TRUE(warnings.empty());
}

TEST_F(SceneLoaderTest, CylinderCapsHoldTheValueGiven) {
  const Scene scene = load(R"({"objects": [
      {"type": "cylinder", "base": [0, 0, 0], "top": [0, 2, 0], "radius": 0.5, "caps": false},
      {"type": "cylinder", "base": [1, 0, 0], "top": [1, 2, 0], "radius": 0.5, "caps": true},
      {"type": "cylinder"}]})");
  ASSERT_EQ(scene.cylinders.size(), 3u);
  EXPECT_FALSE(scene.cylinders[0].caps);
  EXPECT_TRUE(scene.cylinders[1].caps);
  EXPECT_TRUE(scene.cylinders[2].caps);  // closed unless told
  expectVec3(scene.cylinders[0].top, {0, 2, 0});
  EXPECT_FLOAT_EQ(scene.cylinders[0].radius, 0.5f);
  EXPECT_CONTAINS(error(R"({"objects": [{"type": "cylinder", "caps": 1}]})"), "/objects/0/caps");
}

// tests/scene_builder.h keeps materials, names and object ids as this loader does: the same
// scene built both ways has the same ids, material indices and names.
TEST_F(SceneLoaderTest, SceneBuilderAgreesWithTheLoader) {
  const Scene loaded = load(R"({
    "materials": {"red": {"diffuse": [1, 0, 0]}, "default": {"diffuse": [0.5, 0.5, 0.5]}, "glass": {"transmit": [1, 1, 1]}},
    "objects": [{"type": "plane", "material": "glass"},
                {"type": "sphere", "material": "red"},
                {"type": "triangles", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "indices": [[0, 1, 2]]},
                {"type": "cylinder", "caps": false, "material": "glass"},
                {"type": "box", "material": "red"},
                {"type": "sphere", "radius": 2}]})");
  test::SceneBuilder b;
  Material red, grey, glass;
  red.diffuse = Color(1, 0, 0);
  grey.diffuse = Color(0.5f);
  glass.transmit = Color(1.0f);
  b.material("red", red);
  b.material("default", grey);
  b.material("glass", glass);
  EXPECT_EQ(b.plane({0, 0, 0}, {0, 1, 0}, "glass"), 0u);
  EXPECT_EQ(b.sphere({0, 0, 0}, 1.0f, "red"), 1u);
  TriangleMesh tri;
  tri.positions = {glm::vec3(0, 0, 0), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0)};
  tri.triangles = {glm::uvec3(0, 1, 2)};
  EXPECT_EQ(b.mesh(tri), 2u);
  EXPECT_EQ(b.cylinder({0, -1, 0}, {0, 1, 0}, 1.0f, false, "glass"), 3u);
  EXPECT_EQ(b.box(glm::vec3(-1), glm::vec3(1), 1), 4u);  // by index: "red" is material 1
  EXPECT_EQ(b.sphere({0, 0, 0}, 2.0f), 5u);
  const Scene built = b.build();
  EXPECT_EQ(built.materialNames, loaded.materialNames);
  ASSERT_EQ(built.materials.size(), loaded.materials.size());
  for (size_t i = 0; i < built.materials.size(); ++i)
    expectVec3(built.materials[i].diffuse, loaded.materials[i].diffuse);
  ASSERT_EQ(built.spheres.size(), 2u);
  ASSERT_EQ(loaded.spheres.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(built.spheres[i].objectId, loaded.spheres[i].objectId) << i;
    EXPECT_EQ(built.spheres[i].material, loaded.spheres[i].material) << i;
  }
  ASSERT_EQ(loaded.planes.size(), 1u);
  EXPECT_EQ(built.planes[0].objectId, loaded.planes[0].objectId);
  EXPECT_EQ(built.planes[0].material, loaded.planes[0].material);
  ASSERT_EQ(loaded.meshes.size(), 1u);
  EXPECT_EQ(built.meshes[0].objectId, loaded.meshes[0].objectId);
  EXPECT_EQ(built.meshes[0].material, loaded.meshes[0].material);
  ASSERT_EQ(loaded.cylinders.size(), 1u);
  EXPECT_EQ(built.cylinders[0].objectId, loaded.cylinders[0].objectId);
  EXPECT_EQ(built.cylinders[0].material, loaded.cylinders[0].material);
  ASSERT_EQ(loaded.boxes.size(), 1u);
  EXPECT_EQ(built.boxes[0].objectId, loaded.boxes[0].objectId);
  EXPECT_EQ(built.boxes[0].material, loaded.boxes[0].material);
  // What the builder refuses rather than lets disagree.
  EXPECT_THROW(b.sphere({0, 0, 0}, 1.0f, "gold"), std::invalid_argument);
  EXPECT_THROW(b.sphere({0, 0, 0}, 1.0f, 9), std::invalid_argument);
  EXPECT_THROW(b.material("red", red), std::invalid_argument);
  EXPECT_THROW(b.instance(0, AffineTransform()), std::invalid_argument);  // mesh 0 is baked
}

TEST_F(SceneLoaderTest, MaterialsFollowFileOrder) {
  const Scene scene = load(R"({"materials": {"zinc": {}, "apple": {}, "mud": {}}})");
  EXPECT_EQ(scene.materialNames, (std::vector<std::string>{"default", "zinc", "apple", "mud"}));
}

TEST_F(SceneLoaderTest, SceneNameIsFileStem) {
  const Scene scene = loadScene(dir.write("my.scene.json", "{}"), warnings);
  EXPECT_EQ(scene.name, "my.scene");
}

TEST_F(SceneLoaderTest, IntegralFloatIsAcceptedAsInteger) {
  const Scene scene = load(R"({"image": {"width": 100.0, "height": 1e2}})");
  EXPECT_EQ(scene.image.width, 100);
  EXPECT_EQ(scene.image.height, 100);
}

TEST_F(SceneLoaderTest, MeshPathIsRelativeToSceneFile) {
  dir.write("sub/models/quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  const fs::path scene =
      dir.write("sub/scene.json", R"({"objects": [{"type": "mesh", "file": "models/quad.obj"}]})");
  const Scene loaded = loadScene(scene, warnings);
  ASSERT_EQ(loaded.meshes.size(), 1u);
  EXPECT_EQ(loaded.meshes[0].name, "models/quad.obj");
  EXPECT_EQ(loaded.meshes[0].triangles.size(), 2u);
}

TEST_F(SceneLoaderTest, InlineTrianglesAreValidated) {
  const Scene scene = load(R"({"objects": [{"type": "triangles",
    "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]],
    "indices": [[0, 1, 2], [0, 1, 3], [1, 1, 2]]}]})");
  ASSERT_EQ(scene.meshes.size(), 1u);
  EXPECT_EQ(scene.meshes[0].triangles.size(), 1u);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_CONTAINS(warnings[0], "mesh \"/objects/0\": dropped 2 of 3 triangles (2 zero-area)");
}

TEST_F(SceneLoaderTest, MeshWithoutTrianglesIsSkippedWithWarning) {
  const Scene scene = load(R"({"objects": [{"type": "sphere"},
    {"type": "triangles", "vertices": [], "indices": []}]})");
  EXPECT_TRUE(scene.meshes.empty());
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_CONTAINS(warnings[0], "/objects/1");
  EXPECT_CONTAINS(warnings[0], "no triangles");
}

TEST_F(SceneLoaderTest, WarningsDoNotGoToStdout) {
  testing::internal::CaptureStdout();
  load(R"({"objects": [{"type": "triangles", "vertices": [[0, 0, 0]], "indices": [[0, 0, 0]]}]})");
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "");
  EXPECT_EQ(warnings.size(), 2u);  // the dropped triangle, then the empty mesh
}

// ---------------------------------------------------------------- files

TEST_F(SceneLoaderTest, MissingSceneFileNamesIt) {
  const fs::path missing = dir.path() / "nowhere.json";
  try {
    loadScene(missing, warnings);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_CONTAINS(e.what(), missing.string());
    EXPECT_CONTAINS(e.what(), "No such file");
  }
}

TEST_F(SceneLoaderTest, SceneFileThatIsADirectoryIsAnError) {
  try {
    loadScene(dir.path(), warnings);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_CONTAINS(e.what(), dir.path().string());
    EXPECT_CONTAINS(e.what(), "directory");
  }
}

TEST_F(SceneLoaderTest, SyntaxErrorGivesLineAndColumn) {
  const std::string message = error("{\n  \"image\": {\"width\": 10,}\n}");
  EXPECT_CONTAINS(message, "scene.json:2:25:");
  EXPECT_CONTAINS(message, "unexpected '}'");
  EXPECT_CONTAINS(message, "/image");
}

// ---------------------------------------------------------------- OBJ

class ObjLoaderTest : public ::testing::Test {
 protected:
  TempDir dir;
  std::vector<std::string> warnings;
};

TEST_F(ObjLoaderTest, LoadsAllShapesIntoOneMesh) {
  const fs::path file = dir.write("model.obj",
                                  "mtllib missing.mtl\n"
                                  "o tri\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n"
                                  "o quad\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nf -4 -3 -2 -1\n"
                                  "o penta\nv 0 0 2\nv 1 0 2\nv 2 1 2\nv 1 2 2\nv 0 1 2\n"
                                  "vt 0 0\nf 8/1 9/1 10/1 11/1 12/1\n");
  const TriangleMesh mesh = loadObj(file, warnings);
  EXPECT_EQ(mesh.name, file.string());
  EXPECT_EQ(mesh.positions.size(), 12u);
  EXPECT_EQ(mesh.triangles.size(), 1u + 2u + 3u);
  expectVec3(mesh.positions[5], {1, 1, 1});
  for (const auto& t : mesh.triangles) {
    EXPECT_LT(t.x, 12u);
    EXPECT_LT(t.y, 12u);
    EXPECT_LT(t.z, 12u);
  }
  // only the pentagon's corners have a vt: none are kept (loadObj reads no .mtl)
  EXPECT_TRUE(mesh.texcoords[0].empty());
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("texture coordinates (vt) on 5 of a mesh's 12 face corners"),
            std::string::npos)
      << warnings[0];
}

TEST_F(ObjLoaderTest, QuadIsSplitAlongShorterDiagonal) {
  // Diagonal 1-3 (indices 0,2) is shorter than 2-4 (indices 1,3).
  const fs::path file = dir.write("quad.obj", "v 0 0 0\nv 5 -1 0\nv 1 0 0\nv 5 1 0\nf 1 2 3 4\n");
  const TriangleMesh mesh = loadObj(file, warnings);
  ASSERT_EQ(mesh.triangles.size(), 2u);
  EXPECT_EQ(mesh.triangles[0], glm::uvec3(0, 1, 2));
  EXPECT_EQ(mesh.triangles[1], glm::uvec3(0, 2, 3));
}

TEST_F(ObjLoaderTest, OutOfRangeIndexNamesShapeAndFace) {
  std::string obj = "o cube\n";
  for (int i = 0; i < 8; ++i)
    obj += "v " + std::to_string(i) + " 0 " + std::to_string(i % 2) + "\n";
  for (int f = 0; f < 6; ++f) obj += "f 1 2 3\n";
  obj += "f 1 2 12 3\n";  // face 7
  const fs::path file = dir.write("model.obj", obj);
  try {
    loadObj(file, warnings);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_CONTAINS(e.what(), file.string() + ": shape \"cube\", face 7: ");
    EXPECT_CONTAINS(e.what(), "vertex index 12 out of range (8 vertices)");
  }
}

TEST_F(ObjLoaderTest, RelativeIndexBeforeFirstVertexIsAnError) {
  const fs::path file = dir.write("model.obj", "o tri\nv 0 0 0\nv 1 0 0\nf -1 -2 -3\n");
  try {
    loadObj(file, warnings);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_CONTAINS(e.what(), "shape \"tri\", face 1");
    EXPECT_CONTAINS(e.what(), "before the first vertex");
  }
}

TEST_F(ObjLoaderTest, ZeroIndexIsAnError) {
  const fs::path file = dir.write("model.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
  try {
    loadObj(file, warnings);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_CONTAINS(e.what(), file.string());
    EXPECT_CONTAINS(e.what(), "line 4");
  }
}

TEST_F(ObjLoaderTest, MissingFileNamesIt) {
  const fs::path file = dir.path() / "absent.obj";
  try {
    loadObj(file, warnings);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_CONTAINS(e.what(), file.string());
    EXPECT_CONTAINS(e.what(), "cannot open");
  }
}

TEST_F(ObjLoaderTest, FacesWithTooFewVerticesAreWarnedAbout) {
  const fs::path file = dir.write("model.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\nf 1 2 3\n");
  const TriangleMesh mesh = loadObj(file, warnings);
  EXPECT_EQ(mesh.triangles.size(), 1u);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_CONTAINS(warnings[0], "fewer than 3 vertices");
}

// ---------------------------------------------------------------- removeInvalidTriangles

TEST(MeshValidationTest, DropsNonFiniteHugeAndZeroAreaTriangles) {
  TriangleMesh mesh;
  mesh.name = "scenes/x.obj";
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  mesh.positions = {{0, 0, 0},     {1, 0, 0}, {0, 1, 0},   {nan, 0, 0},
                    {1e19f, 0, 0}, {2, 0, 0}, {0, 0, inf}, {-1.7e18f, 0, 1}};
  std::vector<std::string> warnings;
  mesh.triangles = {{0, 1, 2},   // good
                    {0, 3, 2},   // NaN
                    {4, 1, 2},   // beyond 1.8e18
                    {0, 1, 5},   // collinear: zero area
                    {1, 1, 2},   // repeated vertex: zero area
                    {6, 1, 2},   // infinite
                    {7, 1, 2},   // large but allowed
                    {2, 1, 0}};  // good
  removeInvalidTriangles(mesh, warnings);
  ASSERT_EQ(mesh.triangles.size(), 3u);
  EXPECT_EQ(mesh.triangles[0], glm::uvec3(0, 1, 2));
  EXPECT_EQ(mesh.triangles[1], glm::uvec3(7, 1, 2));
  EXPECT_EQ(mesh.triangles[2], glm::uvec3(2, 1, 0));
  EXPECT_EQ(mesh.positions.size(), 8u);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0],
            "mesh \"scenes/x.obj\": dropped 5 of 8 triangles "
            "(2 zero-area, 3 non-finite or beyond 1.8e18)");
}

TEST(MeshValidationTest, KeepsGoodMeshWithoutWarning) {
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {1e-20f, 0, 0}, {0, 1e-20f, 0}};  // tiny but not zero in double
  mesh.triangles = {{0, 1, 2}};
  std::vector<std::string> warnings;
  removeInvalidTriangles(mesh, warnings);
  EXPECT_EQ(mesh.triangles.size(), 1u);
  EXPECT_TRUE(warnings.empty());
}

TEST(MeshValidationTest, DropsOutOfRangeIndices) {
  TriangleMesh mesh;
  mesh.name = "m";
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.triangles = {{0, 1, 3}, {0, 1, 2}};
  std::vector<std::string> warnings;
  removeInvalidTriangles(mesh, warnings);
  EXPECT_EQ(mesh.triangles.size(), 1u);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_CONTAINS(warnings[0], "1 index out of range");
}

// ---------------------------------------------------------------- bad input

struct BadInput {
  const char* name;
  const char* json;
  std::vector<std::string> expected;  // parts the one-line message must contain
  const char* obj = nullptr;          // written as model.obj beside the scene when set
};

void PrintTo(const BadInput& input, std::ostream* os) { *os << input.name; }

class BadInputTest : public SceneLoaderTest, public ::testing::WithParamInterface<BadInput> {};

TEST_P(BadInputTest, ThrowsInputErrorNamingThePlace) {
  const BadInput& input = GetParam();
  if (input.obj) dir.write("model.obj", input.obj);
  const std::string message = error(input.json);
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_CONTAINS(message, "scene.json");
  for (const auto& part : input.expected) EXPECT_CONTAINS(message, part);
}

const std::string kCube = "o cube\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n";

INSTANTIATE_TEST_SUITE_P(
    SceneLoader, BadInputTest,
    ::testing::Values(
        // syntax
        BadInput{"NaN",
                 R"({"camera": {"fov_y": NaN}})",
                 {"scene.json:1:22:", "invalid literal", "/camera/fov_y"}},
        BadInput{"Infinity",
                 R"({"render": {"min_weight": Infinity}})",
                 {":1:27:", "invalid literal", "/render/min_weight"}},
        BadInput{"EmptyFile", "", {"scene.json:1:1:", "unexpected end of input"}},
        BadInput{"TrailingGarbage", "{} x", {":1:4:", "expected end of input"}},
        BadInput{"MissingComma",
                 "{\"image\": {\"width\": 1 \"height\": 2}}",
                 {":1:30:", "unexpected string literal", "/image"}},  // nlohmann: the token's end
        BadInput{"Comment", "{ // note\n}", {":1:3:", "invalid literal"}},
        // numbers beyond range
        BadInput{"FloatOverflow",
                 R"({"camera": {"fov_y": 1e39}})",
                 {"/camera/fov_y", "outside the float range"}},
        BadInput{"NegativeFloatOverflow",
                 R"({"objects": [{"type": "sphere", "center": [0, -1e39, 0]}]})",
                 {"/objects/0/center/1", "float range"}},
        BadInput{"DoubleOverflow",
                 R"({"objects": [{"type": "sphere", "radius": 1e999}]})",
                 {"/objects/0/radius", "overflow"}},
        BadInput{"DoubleOverflowInArray",
                 R"({"objects": [{"type": "sphere"}, )"
                 R"({"type": "sphere", "center": [0, 1, 1e999]}]})",
                 {"/objects/1/center/2", "overflow"}},
        BadInput{"HugeInteger",
                 R"({"image": {"width": 99999999999999999999}})",
                 {"/image/width", "[1, 32768]"}},
        // duplicate keys
        BadInput{"DuplicateKey",
                 R"({"image": {"width": 10, "width": 20}})",
                 {"/image/width", "duplicate key"}},
        BadInput{"DuplicateSection",
                 R"({"camera": {}, "render": {}, "camera": {}})",
                 {"/camera", "duplicate key"}},
        BadInput{"DuplicateInArray",
                 R"({"objects": [{}, {"type": "sphere", "type": "plane"}]})",
                 {"/objects/1/type", "duplicate"}},
        // wrong types
        BadInput{"RadiusString",
                 R"({"objects": [{"type": "sphere", "radius": "big"}]})",
                 {"/objects/0/radius", "expected a number", "\"big\""}},
        BadInput{"ColorTwoElements",
                 R"({"materials": {"m": {"diffuse": [1, 0]}}})",
                 {"/materials/m/diffuse", "expected an array of 3 numbers", "an array of 2"}},
        BadInput{"ColorElementString",
                 R"({"render": {"background": [0, "x", 0]}})",
                 {"/render/background/1", "expected a number"}},
        BadInput{"WidthFraction",
                 R"({"image": {"width": 2.5}})",
                 {"/image/width", "expected an integer", "2.5"}},
        BadInput{"TopLevelArray", "[1, 2]", {"(top level)", "expected an object"}},
        BadInput{"SectionNotObject", R"({"camera": [0, 0, 5]})", {"/camera", "expected an object"}},
        BadInput{"ObjectsNotArray",
                 R"({"objects": {"type": "sphere"}})",
                 {"/objects", "expected an array"}},
        BadInput{"ObjectNotObject", R"({"objects": [3]})", {"/objects/0", "expected an object"}},
        BadInput{"MaterialNameNotString",
                 R"({"objects": [{"type": "sphere", "material": 1}]})",
                 {"/objects/0/material", "expected a string"}},
        BadInput{"TypeNotString",
                 R"({"lights": [{"type": true}]})",
                 {"/lights/0/type", "expected a string"}},
        BadInput{"SpecularModelNotString",
                 R"({"render": {"specular_model": null}})",
                 {"/render/specular_model", "expected a string"}},
        BadInput{
            "MaxDepthBool", R"({"render": {"max_depth": true}})", {"/render/max_depth", "integer"}},
        // unknown keys
        BadInput{"UnknownTopLevel",
                 R"({"camra": {}})",
                 {"/camra", "unknown key", "did you mean \"camera\"?"}},
        BadInput{"UnknownObjectKey",
                 R"({"objects": [{"type": "sphere", "raduis": 2}]})",
                 {"/objects/0/raduis", "unknown key \"raduis\"", "did you mean \"radius\"?"}},
        BadInput{"KeyOfAnotherType",
                 R"({"objects": [{"type": "plane", "radius": 2}]})",
                 {"/objects/0/radius", "unknown key"}},
        BadInput{"UnknownLightKey",
                 R"({"lights": [{"type": "point", "position": [0, 0, 0], )"
                 R"("colour": [1, 1, 1]}]})",
                 {"/lights/0/colour", "did you mean \"color\"?"}},
        BadInput{"UnknownMaterialKey",
                 R"({"materials": {"m": {"difuse": [1, 1, 1]}}})",
                 {"/materials/m/difuse", "did you mean \"diffuse\"?"}},
        BadInput{"UnknownCheckerKey",
                 R"({"materials": {"m": {"checker": {"colour": [1, 1, 1]}}}})",
                 {"/materials/m/checker/colour", "did you mean \"color\"?"}},
        BadInput{"UnknownSectionKey",
                 R"({"render": {"max_dept": 2}})",
                 {"/render/max_dept", "did you mean \"max_depth\"?"}},
        BadInput{"UnknownImageKey",
                 R"({"image": {"depth": 2}})",
                 {"/image/depth", "unknown key", "expected one of width, height"}},
        BadInput{"UnknownCameraKey",
                 R"({"camera": {"fov": 30}})",
                 {"/camera/fov", "did you mean \"fov_y\"?"}},
        BadInput{"UnknownKeyWithSlash", R"({"a/b~c": 1})", {"/a~1b~0c", "unknown key \"a/b~c\""}},
        BadInput{
            "UnknownKeyWithNewline", R"({"a\nb": 1})", {"/a\\u000ab", "unknown key \"a\\nb\""}},
        // referenced files
        BadInput{"MissingObj",
                 R"({"objects": [{"type": "mesh", "file": "missing.obj"}]})",
                 {"/objects/0/file", "missing.obj", "cannot open"}},
        BadInput{"ObjIsDirectory",
                 R"({"objects": [{"type": "mesh", "file": "."}]})",
                 {"/objects/0/file", "directory"}},
        BadInput{"ObjEmptyName",
                 R"({"objects": [{"type": "mesh", "file": ""}]})",
                 {"/objects/0/file", "must name an OBJ file"}},
        BadInput{"ObjFaceOutOfRange",
                 R"({"objects": [{"type": "sphere"}, {"type": "mesh", "file": "model.obj"}]})",
                 {"/objects/1/file",
                  "model.obj: shape \"cube\", face 2: vertex index 9 out of range (3 vertices)"},
                 kCube.c_str()},
        // values out of range
        BadInput{"RadiusZero",
                 R"({"objects": [{"type": "sphere", "radius": 0}]})",
                 {"/objects/0/radius", "must be > 0, got 0"}},
        BadInput{"RadiusNegative",
                 R"({"objects": [{"type": "sphere", "radius": -1}]})",
                 {"/objects/0/radius", "must be > 0, got -1"}},
        BadInput{"UpZero", R"({"camera": {"up": [0, 0, 0]}})", {"/camera/up", "non-zero"}},
        BadInput{"UpParallel",
                 R"({"camera": {"from": [0, 0, 5], "to": [0, 0, 0], "up": [0, 0, -3]}})",
                 {"/camera/up", "parallel"}},
        BadInput{"DefaultUpParallel",
                 R"({"camera": {"from": [0, 5, 0]}})",
                 {"/camera", "parallel", "up"}},
        BadInput{"FromEqualsTo",
                 R"({"camera": {"from": [1, 2, 3], "to": [1, 2, 3]}})",
                 {"/camera/to", "same point"}},
        BadInput{"FromEqualsDefaultTo",
                 R"({"camera": {"from": [0, 0, 0]}})",
                 {"/camera/from", "same point"}},
        BadInput{"PlaneNormalZero",
                 R"({"objects": [{"type": "plane", "normal": [0, 0, 0]}]})",
                 {"/objects/0/normal", "non-zero"}},
        BadInput{"DirectionZero",
                 R"({"lights": [{"type": "directional", "direction": [0, 0, 0]}]})",
                 {"/lights/0/direction", "non-zero"}},
        BadInput{"FovZero", R"({"camera": {"fov_y": 0}})", {"/camera/fov_y", "(0, 180)"}},
        BadInput{
            "Fov180", R"({"camera": {"fov_y": 180}})", {"/camera/fov_y", "(0, 180)", "got 180"}},
        BadInput{"FovNegative", R"({"camera": {"fov_y": -5}})", {"/camera/fov_y", "(0, 180)"}},
        BadInput{"IorZero",
                 R"({"materials": {"glass": {"ior": 0}}})",
                 {"/materials/glass/ior", "must be > 0"}},
        BadInput{"IorNegative",
                 R"({"materials": {"glass": {"ior": -1.5}}})",
                 {"/materials/glass/ior", "must be > 0, got -1.5"}},
        BadInput{"AttenuationDistanceZero",
                 R"({"materials": {"glass": {"attenuation_distance": 0}}})",
                 {"/materials/glass/attenuation_distance", "must be > 0"}},
        BadInput{"AttenuationDistanceNegative",
                 R"({"materials": {"glass": {"attenuation_distance": -2}}})",
                 {"/materials/glass/attenuation_distance", "must be > 0, got -2"}},
        BadInput{"AttenuationColorAboveOne",
                 R"({"materials": {"glass": {"attenuation_color": [0.5, 1.5, 0]}}})",
                 {"/materials/glass/attenuation_color/1", "must be <= 1", "1.5"}},
        BadInput{"AttenuationColorNegative",
                 R"({"materials": {"glass": {"attenuation_color": [0.5, 0, -0.5]}}})",
                 {"/materials/glass/attenuation_color/2", "must be >= 0"}},
        BadInput{"NegativeDiffuse",
                 R"({"materials": {"m": {"diffuse": [0.5, -0.1, 0]}}})",
                 {"/materials/m/diffuse/1", "must be >= 0", "-0.1"}},
        BadInput{"NegativeMaterialAmbient",
                 R"({"materials": {"m": {"ambient": [-1, 0, 0]}}})",
                 {"/materials/m/ambient/0", ">= 0"}},
        BadInput{"NegativeSpecular",
                 R"({"materials": {"m": {"specular": [0, 0, -1]}}})",
                 {"/materials/m/specular/2", ">= 0"}},
        BadInput{"NegativeEmission",
                 R"({"materials": {"m": {"emission": [0, 0, -1]}}})",
                 {"/materials/m/emission/2", ">= 0"}},
        BadInput{"NegativeReflect",
                 R"({"materials": {"m": {"reflect": [-1, 0, 0]}}})",
                 {"/materials/m/reflect/0", ">= 0"}},
        BadInput{"NegativeTransmit",
                 R"({"materials": {"m": {"transmit": [0, -1, 0]}}})",
                 {"/materials/m/transmit/1", ">= 0"}},
        BadInput{"NegativeCheckerColor",
                 R"({"materials": {"m": {"checker": {"color": [0, -1, 0]}}}})",
                 {"/materials/m/checker/color/1", ">= 0"}},
        BadInput{"CheckerSizeZero",
                 R"({"materials": {"m": {"checker": {"size": 0}}}})",
                 {"/materials/m/checker/size", "> 0"}},
        BadInput{"NegativeShininess",
                 R"({"materials": {"m": {"shininess": -2}}})",
                 {"/materials/m/shininess", ">= 0"}},
        BadInput{"NegativeLightColor",
                 R"({"lights": [{"type": "point", "position": [0, 0, 0], )"
                 R"("color": [1, -1, 1]}]})",
                 {"/lights/0/color/1", ">= 0"}},
        BadInput{"NegativeIntensity",
                 R"({"lights": [{"type": "directional", "direction": [0,-1,0], "intensity": -1}]})",
                 {"/lights/0/intensity", ">= 0"}},
        BadInput{"IntensityOverflow",
                 R"({"lights": [{"type": "point", "position": [0, 0, 0], )"
                 R"("color": [3e38, 0, 0], "intensity": 10}]})",
                 {"/lights/0/intensity", "overflows"}},
        BadInput{"NegativeAttenuation",
                 R"({"lights": [{"type": "point", "position": [0, 0, 0], )"
                 R"("attenuation": [1, -1, 0]}]})",
                 {"/lights/0/attenuation/1", ">= 0"}},
        BadInput{"ZeroAttenuation",
                 R"({"lights": [{"type": "point", "position": [0, 0, 0], )"
                 R"("attenuation": [0, 0, 0]}]})",
                 {"/lights/0/attenuation", "all zero"}},
        BadInput{"NegativeRenderAmbient",
                 R"({"render": {"ambient": [-0.5, 0, 0]}})",
                 {"/render/ambient/0", ">= 0"}},
        BadInput{"NegativeBackground",
                 R"({"render": {"background": [0, 0, -0.5]}})",
                 {"/render/background/2", ">= 0"}},
        BadInput{"WidthZero",
                 R"({"image": {"width": 0}})",
                 {"/image/width", "must be in [1, 32768], got 0"}},
        BadInput{"WidthTooLarge", R"({"image": {"width": 32769}})", {"/image/width", "[1, 32768]"}},
        BadInput{"HeightNegative", R"({"image": {"height": -1}})", {"/image/height", "[1, 32768]"}},
        BadInput{"NegativeMaxDepth",
                 R"({"render": {"max_depth": -1}})",
                 {"/render/max_depth", "must be in [0, 256], got -1"}},
        BadInput{"MaxDepthBeyondLimit",
                 R"({"render": {"max_depth": 257}})",
                 {"/render/max_depth", "must be in [0, 256], got 257"}},
        BadInput{"UnknownAa", R"({"image": {"aa": "fancy"}})", {"/image/aa", "adaptive"}},
        BadInput{"SppZero", R"({"image": {"spp": 0}})", {"/image/spp", "[1, 4096]"}},
        BadInput{"AaDepthTooDeep", R"({"image": {"aa_depth": 7}})", {"/image/aa_depth", "[0, 6]"}},
        BadInput{"UnknownFresnel",
                 R"({"materials": {"g": {"fresnel": "fast"}}})",
                 {"/materials/g/fresnel", "schlick"}},
        BadInput{"RayBudgetZero",
                 R"({"render": {"ray_budget": 0}})",
                 {"/render/ray_budget", "[1, 1073741824]"}},
        BadInput{"RayBudgetTooBig",
                 R"({"render": {"ray_budget": 1073741825}})",
                 {"/render/ray_budget", "[1, 1073741824]"}},
        BadInput{"NegativeMinWeight",
                 R"({"render": {"min_weight": -0.1}})",
                 {"/render/min_weight", "must be >= 0"}},
        BadInput{"UnknownMaterial",
                 R"({"materials": {"gold": {}}, )"
                 R"("objects": [{"type": "sphere", "material": "golf"}]})",
                 {"/objects/0/material", "unknown material \"golf\"", "did you mean \"gold\"?"}},
        BadInput{"UnknownMaterialNoHint",
                 R"({"objects": [{"type": "plane", "material": "marble"}]})",
                 {"/objects/0/material", "unknown material \"marble\""}},
        BadInput{"UnknownObjectType",
                 R"({"objects": [{"type": "cube"}]})",
                 {"/objects/0/type", "unknown object type \"cube\""}},
        BadInput{"MisspelledObjectType",
                 R"({"objects": [{"type": "sphre"}]})",
                 {"/objects/0/type", "did you mean \"sphere\"?"}},
        BadInput{"UnknownLightType",
                 R"({"lights": [{"type": "area"}]})",
                 {"/lights/0/type", "unknown light type \"area\""}},
        BadInput{"MissingObjectType",
                 R"({"objects": [{"radius": 1}]})",
                 {"/objects/0", "missing required key \"type\""}},
        BadInput{"MissingLightType",
                 R"({"lights": [{}]})",
                 {"/lights/0", "missing required key \"type\""}},
        BadInput{"MissingPosition",
                 R"({"lights": [{"type": "point"}]})",
                 {"/lights/0", "missing required key \"position\""}},
        BadInput{"MissingDirection",
                 R"({"lights": [{"type": "directional"}]})",
                 {"/lights/0", "\"direction\""}},
        BadInput{
            "MissingMeshFile", R"({"objects": [{"type": "mesh"}]})", {"/objects/0", "\"file\""}},
        BadInput{"MissingVertices",
                 R"({"objects": [{"type": "triangles", "indices": []}]})",
                 {"/objects/0", "\"vertices\""}},
        BadInput{"TriangleIndexOutOfRange",
                 R"({"objects": [{"type": "triangles", )"
                 R"("vertices": [[0,0,0],[1,0,0],[0,1,0]], "indices": [[0,1,2],[0,1,3]]}]})",
                 {"/objects/0/indices/1/2", "vertex index 3 out of range (3 vertices)"}},
        BadInput{"TriangleIndexNegative",
                 R"({"objects": [{"type": "triangles", )"
                 R"("vertices": [[0,0,0],[1,0,0],[0,1,0]], "indices": [[0,-1,2]]}]})",
                 {"/objects/0/indices/0/1", "out of range"}},
        BadInput{"TriangleIndexFraction",
                 R"({"objects": [{"type": "triangles", )"
                 R"("vertices": [[0,0,0],[1,0,0],[0,1,0]], "indices": [[0,1.5,2]]}]})",
                 {"/objects/0/indices/0/1", "expected an integer"}},
        BadInput{"TriangleTwoIndices",
                 R"({"objects": [{"type": "triangles", )"
                 R"("vertices": [[0,0,0],[1,0,0],[0,1,0]], "indices": [[0,1]]}]})",
                 {"/objects/0/indices/0", "3 vertex indices"}},
        BadInput{"VertexTwoCoordinates",
                 R"({"objects": [{"type": "triangles", )"
                 R"("vertices": [[0,0,0],[1,0]], "indices": []}]})",
                 {"/objects/0/vertices/1", "array of 3 numbers"}},
        BadInput{"UnknownSpecularModel",
                 R"({"render": {"specular_model": "cook-torrance"}})",
                 {"/render/specular_model", "unknown specular model \"cook-torrance\"",
                  "phong or blinn"}},
        // shapes with no extent: the error names the member that makes it so, or the object
        // when that member is the default
        BadInput{"CylinderTopOnItsBase",
                 R"({"objects": [{"type": "cylinder", "base": [2, 1, 0], "top": [2, 1, 0]}]})",
                 {"/objects/0/top", "\"base\" and \"top\" are the same point"}},
        BadInput{"CylinderBaseOnTheDefaultTop",
                 R"({"objects": [{"type": "cylinder", "base": [0, 1, 0]}]})",
                 {"/objects/0:", "\"base\" and \"top\" are the same point"}},
        BadInput{"BoxMaxBelowMin",
                 R"({"objects": [{"type": "box", "min": [0, 0, 0], "max": [1, 0, 1]}]})",
                 {"/objects/0/max", "must exceed \"min\" in every coordinate"}},
        BadInput{"BoxMinAboveTheDefaultMax",
                 R"({"objects": [{"type": "box", "min": [0, 2, 0]}]})",
                 {"/objects/0:", "must exceed \"min\" in every coordinate"}},
        BadInput{"OrthographicHeightZero",
                 R"({"camera": {"projection": "orthographic", "height": 0}})",
                 {"/camera/height", "must be a positive number", "got 0"}},
        BadInput{"BluePowerOverflows",
                 R"({"lights": [{"type": "point", "color": [1, 1, 1e30], "intensity": 1e10}]})",
                 {"/lights/0/intensity", "color x intensity overflows the float range"}}),
    [](const ::testing::TestParamInfo<BadInput>& info) { return std::string(info.param.name); });

}  // namespace

// ---------------------------------------------------------------- spot lights, orthographic
// cameras

TEST_F(SceneLoaderTest, SpotLightTakesItsConeInDegrees) {
  const Scene s =
      load(R"({"lights": [{"type": "spot", "position": [0, 4, 0], "direction": [0, -2, 0],
                                       "inner_angle": 10, "outer_angle": 30, "intensity": 3}]})");
  ASSERT_EQ(s.lights.size(), 1u);
  const auto* spot = std::get_if<SpotLight>(&s.lights[0]);
  ASSERT_NE(spot, nullptr);
  expectVec3(spot->point.position, {0, 4, 0});
  expectVec3(spot->direction, {0, -1, 0});
  EXPECT_NEAR(spot->cosInner, std::cos(10.0 * std::numbers::pi / 180), 1e-7);
  EXPECT_NEAR(spot->cosOuter, std::cos(30.0 * std::numbers::pi / 180), 1e-7);
  expectVec3(spot->point.intensity, glm::vec3(3.0f));
}

TEST_F(SceneLoaderTest, SpotConeMustOpenOutwards) {
  EXPECT_CONTAINS(
      error(R"({"lights": [{"type": "spot", "position": [0, 4, 0], "direction": [0, -1, 0],
                                        "inner_angle": 30, "outer_angle": 20}]})"),
      "inner_angle < outer_angle");
  EXPECT_CONTAINS(error(R"({"lights": [{"type": "spot", "position": [0, 4, 0]}]})"), "direction");
}

TEST_F(SceneLoaderTest, OrthographicCameraTakesAHeight) {
  const Scene s = load(R"({"camera": {"projection": "orthographic", "height": 6}})");
  EXPECT_EQ(s.camera.projection, Projection::Orthographic);
  EXPECT_FLOAT_EQ(s.camera.orthoHeight, 6.0f);
  EXPECT_CONTAINS(error(R"({"camera": {"projection": "orthographic", "fov_y": 30}})"),
                  "perspective cameras only");
  EXPECT_CONTAINS(error(R"({"camera": {"height": 3}})"), "orthographic cameras only");
  EXPECT_CONTAINS(error(R"({"camera": {"projection": "fisheye"}})"), "\"orthographic\"");
}

// ---------------------------------------------------------------- re-centring far scenes

TEST_F(SceneLoaderTest, FarSceneIsReCentredOnItsCameraBeforeRounding) {
  // At 1e4 float spacing is 2^-10; taken relative to the camera in double first, the sphere's
  // offset of 0.3 survives to float's precision near 0.
  const Scene s = load(R"({"camera": {"from": [10000, 10000, 10007], "to": [10000, 10000, 10000]},
                           "lights": [{"type": "point", "position": [10004, 10007, 10006]}],
                           "objects": [{"type": "sphere", "center": [10000.3, 10000, 10000], "radius": 1},
                                       {"type": "sphere", "radius": 1, "transform": [{"translate": [10000.3, 10000, 10000]}]},
                                       {"type": "triangles", "vertices": [[10000.3, 10000, 10000], [10001, 10000, 10000], [10000, 10001, 10000]],
                                        "indices": [[0, 1, 2]]}]})");
  EXPECT_EQ(s.origin, glm::dvec3(10000, 10000, 10007));
  expectVec3(s.camera.from, {0, 0, 0});
  expectVec3(s.camera.to, {0, 0, -7});
  EXPECT_EQ(std::get<PointLight>(s.lights[0]).position, glm::vec3(4, 7, -1));
  EXPECT_EQ(s.spheres[0].center.x, float(10000.3 - 10000.0));  // not float(10000.3) − 10000
  EXPECT_NE(float(10000.3) - 10000.0f, float(10000.3 - 10000.0));
  const glm::dvec3 c = s.transforms[s.spheres[1].transform].pointToWorld(glm::dvec3(0.0));
  EXPECT_NEAR(c.x, 0.3, 1e-12);
  EXPECT_NEAR(c.z, -7.0, 1e-12);
  EXPECT_EQ(s.meshes[0].positions[0].x, float(10000.3 - 10000.0));
}

TEST_F(SceneLoaderTest, NearSceneIsKeptAsWritten) {
  const Scene s = load(
      R"({"camera": {"from": [0, 63, 5]}, "objects": [{"type": "sphere", "center": [0.1, 0.2, 0.3]}]})");
  EXPECT_EQ(s.origin, glm::dvec3(0.0));
  expectVec3(s.spheres[0].center, {0.1f, 0.2f, 0.3f});
}

TEST_F(ObjLoaderTest, VertexWeightLinesAreIgnored) {
  // tinyobjloader's "vw" skin-weight lines are not used, and a joint index of 1e40 made its parser
  // convert inf to int (found by fuzzing; UBSan flags it under make test-asan): they become
  // comments, and the lines after them keep their numbers.
  const fs::path file = dir.write(
      "weights.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvw 1e40 0 0.5\n  vw\t0 1 1\nf 1 2 3\nf 1 2 9\n");
  try {
    loadObj(file, warnings);
    ADD_FAILURE() << "the out-of-range face loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("face"), std::string::npos) << e.what();
  }
  const fs::path good =
      dir.write("good.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvw 1e40 0 0.5\nf 1 2 3\n");
  EXPECT_EQ(loadObj(good, warnings).triangles.size(), 1u);
  // A lone '\r' ends a line for tinyobjloader too (the fuzzer's second find).
  const fs::path cr = dir.write("cr.obj", "v 0 0 0\rv 1 0 0\rv 0 1 0\r\rvw\t1e40 0 0.5\rf 1 2 3\r");
  EXPECT_EQ(loadObj(cr, warnings).triangles.size(), 1u);
  // and the face-index check sees faces after one
  const fs::path wrap = dir.write("wrap.obj", "v 0 0 0\rv 1 0 0\rv 0 1 0\rf 1 2 4294967299\r");
  EXPECT_THROW(loadObj(wrap, warnings), InputError);
}
