// A scene file with several mistakes reports each (without cascades, at most 20); files by kind
// (OBJ as a scene, refused extensions); the warning for a scene that nothing lights.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "input_error.h"
#include "scene_loader.h"
#include "unlit_scene.h"

namespace fs = std::filesystem;
using namespace rt;

namespace {

#define EXPECT_CONTAINS(haystack, needle)                          \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) \
      << "expected to find: " << (needle) << "\n                in: " << (haystack)

class SceneMistakes : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("rt_scene_mistakes_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, const std::string& text) {
    const fs::path file = dir_ / name;
    std::ofstream(file, std::ios::binary) << text;
    return file;
  }

  // The errors (one per line) of loading `json` as scene.json; none when it loads.
  std::vector<std::string> errors(const std::string& json) {
    try {
      loadScene(write("scene.json", json), warnings);
    } catch (const InputError& e) {
      return e.errors();
    }
    return {};
  }

  std::string located(const std::string& pointerAndMessage) const {
    return (dir_ / "scene.json").string() + ": " + pointerAndMessage;
  }

  fs::path dir_;
  std::vector<std::string> warnings;
};

// ---------------------------------------------------------------- several mistakes

TEST_F(SceneMistakes, MistakesInDifferentSectionsAreEachReportedInOrder) {
  const auto lines = errors(R"({
    "image": {"width": 0},
    "lights": [{"type": "point", "position": [0, 1, 0]}, {"type": "point"}],
    "objects": [{"type": "sphere", "radius": -1}, {"type": "sphere"}]})");
  EXPECT_EQ(lines, (std::vector<std::string>{
                       located("/image/width: must be in [1, 32768], got 0"),
                       located("/lights/1: missing required key \"position\""),
                       located("/objects/0/radius: must be > 0, got -1"),
                   }));
}

TEST_F(SceneMistakes, EveryUnknownKeyOfAnObjectHasItsOwnLine) {
  const auto lines = errors(R"({"objects": [
    {"type": "sphere", "centre": [0, 0, 0], "radius": 1, "colour": [1, 0, 0], "raduis": 2}]})");
  EXPECT_EQ(lines,
            (std::vector<std::string>{
                located("/objects/0/centre: unknown key \"centre\"; did you mean \"center\"?"),
                located("/objects/0/colour: unknown key \"colour\" (expected one of type, "
                        "center, radius, material, transform)"),
                located("/objects/0/raduis: unknown key \"raduis\"; did you mean \"radius\"?"),
            }));
}

TEST_F(SceneMistakes, UnknownTopLevelKeysDoNotStopTheSections) {
  const auto lines = errors(R"({"light": [], "objetcs": [], "image": {"spp": 0}})");
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], located("/light: unknown key \"light\"; did you mean \"lights\"?"));
  EXPECT_EQ(lines[1], located("/objetcs: unknown key \"objetcs\"; did you mean \"objects\"?"));
  EXPECT_CONTAINS(lines[2], "/image/spp: must be");
}

// A material with a bad value still names a material: the objects using it report nothing, and
// an error in one object leaves the next to be checked.
TEST_F(SceneMistakes, ABadMaterialKeepsItsNameAndObjectsAreCheckedOneByOne) {
  const auto lines = errors(R"({
    "materials": {"red": {"diffuse": [1, -1, 0]}, "blue": {"shine": 3}},
    "objects": [{"type": "sphere", "material": "red"},
                {"type": "box", "material": "blue", "min": [1, 1, 1], "max": [0, 0, 0]},
                {"type": "sphere", "material": "blue"},
                {"type": "plane", "material": "green"}]})");
  ASSERT_EQ(lines.size(), 4u) << ::testing::PrintToString(lines);
  EXPECT_EQ(lines[0], located("/materials/red/diffuse/1: colour components must be >= 0, got -1"));
  EXPECT_CONTAINS(lines[1], "/materials/blue/shine: unknown key \"shine\"");
  EXPECT_EQ(lines[2], located("/objects/1/max: must exceed \"min\" in every coordinate"));
  EXPECT_EQ(lines[3], located("/objects/3/material: unknown material \"green\" (not defined in "
                              "\"materials\")"));
}

// When the materials cannot be read at all, no object's material name is reported unknown.
TEST_F(SceneMistakes, UnreadableMaterialsAreOneError) {
  const auto lines = errors(R"({"materials": [1, 2],
    "objects": [{"type": "sphere", "material": "red"}, {"type": "sphere", "material": "blue"}]})");
  EXPECT_EQ(
      lines,
      (std::vector<std::string>{located("/materials: expected an object, got an array of 2")}));
}

// The camera's "from" is read for the re-centring and again as the camera: one mistake, one line.
TEST_F(SceneMistakes, AMistakeReadTwiceIsReportedOnce) {
  const auto lines = errors(R"({"camera": {"from": [0, 0, 1e39]}})");
  ASSERT_EQ(lines.size(), 1u) << ::testing::PrintToString(lines);
  EXPECT_CONTAINS(lines[0], "/camera/from/2");
}

std::string spheresWithNegativeRadii(int count) {
  std::string json = R"({"objects": [)";
  for (int i = 0; i < count; ++i)
    json += std::string(i ? ", " : "") + R"({"type": "sphere", "radius": -1})";
  return json + "]}";
}

TEST_F(SceneMistakes, TwentyErrorsAreShownThenANoteThatThereAreMore) {
  const auto lines = errors(spheresWithNegativeRadii(25));
  ASSERT_EQ(lines.size(), 21u);
  for (int i = 0; i < 20; ++i)
    EXPECT_EQ(lines[size_t(i)],
              located("/objects/" + std::to_string(i) + "/radius: must be > 0, got -1"));
  EXPECT_EQ(lines[20],
            (dir_ / "scene.json").string() + ": more errors follow; only the first 20 are shown");
}

TEST_F(SceneMistakes, ExactlyTwentyErrorsHaveNoNote) {
  const auto lines = errors(spheresWithNegativeRadii(20));
  ASSERT_EQ(lines.size(), 20u);
  EXPECT_EQ(lines.back(), located("/objects/19/radius: must be > 0, got -1"));
}

// The cap counts lines: one object's unknown keys past it stop there too.
TEST_F(SceneMistakes, TheCapCountsEachUnknownKey) {
  std::string json = R"({"objects": [{"type": "sphere")";
  for (int i = 0; i < 30; ++i) json += ", \"k" + std::to_string(i) + "\": 0";
  const auto lines = errors(json + "}]}");
  ASSERT_EQ(lines.size(), 21u);
  EXPECT_CONTAINS(lines[19], "/objects/0/k19: unknown key");
  EXPECT_CONTAINS(lines[20], "only the first 20 are shown");
}

TEST_F(SceneMistakes, ASyntaxErrorIsTheOnlyError) {
  const auto lines = errors("{\"image\": {\"width\": 0},\n \"objects\": [}");
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_CONTAINS(lines[0], "scene.json:2:");
}

// ---------------------------------------------------------------- file kinds

TEST_F(SceneMistakes, KnownModelFormatsAreRefusedNamingTheKindsRead) {
  for (const char* name : {"bunny.ply", "part.STL", "tree.fbx"}) {
    const fs::path file = write(name, "ply\nformat ascii 1.0\nend_header\n");
    try {
      loadScene(file, warnings);
      ADD_FAILURE() << name << " loaded";
    } catch (const InputError& e) {
      const std::string ext = file.extension().string();
      EXPECT_EQ(std::string(e.what()),
                file.string() + ": rt does not read " + ext +
                    " files; it reads JSON scenes (.json, or no extension), glTF 2.0 (.gltf, "
                    ".glb) and Wavefront OBJ (.obj); convert the model to glTF or OBJ");
    }
  }
}

TEST_F(SceneMistakes, OtherExtensionsAreRefusedAndJsonNeedsNone) {
  try {
    loadScene(write("scene.txt", "{}"), warnings);
    ADD_FAILURE() << "scene.txt loaded";
  } catch (const InputError& e) {
    EXPECT_CONTAINS(e.what(), "rt does not read .txt files; it reads JSON scenes");
    EXPECT_EQ(std::string(e.what()).find("convert"), std::string::npos) << e.what();
  }
  const std::string json = R"({"image": {"width": 7, "height": 5}})";
  EXPECT_EQ(loadScene(write("scene", json), warnings).image.width, 7);
  EXPECT_EQ(loadScene(write("SCENE.JSON", json), warnings).image.width, 7);
}

// An OBJ as the scene: its mesh, the default framing at 640 × 480 and a headlight at the camera,
// as a glTF file without camera and lights gets.
TEST_F(SceneMistakes, AnObjFileIsASceneFramedAndLit) {
  const Scene scene = loadScene("scenes/icosahedron.obj", warnings);
  EXPECT_TRUE(warnings.empty());
  EXPECT_EQ(scene.name, "icosahedron");
  ASSERT_EQ(scene.meshes.size(), 1u);
  EXPECT_EQ(scene.meshes[0].triangles.size(), 20u);
  EXPECT_EQ(scene.materials.size(), 1u);
  EXPECT_EQ(scene.image.width, 640);
  EXPECT_EQ(scene.image.height, 480);
  // The file's centre is (2.3, -0.35, 0.9); the bounds' centre is near it.
  EXPECT_NEAR(scene.camera.to.x, 2.3f, 1e-5f);
  EXPECT_NEAR(scene.camera.to.z, 0.9f, 1e-5f);
  EXPECT_GT(scene.camera.from.z, scene.camera.to.z);  // from the front
  EXPECT_FLOAT_EQ(scene.camera.fovY, 45.0f);
  ASSERT_EQ(scene.lights.size(), 1u);
  const auto* headlight = std::get_if<PointLight>(&scene.lights[0]);
  ASSERT_NE(headlight, nullptr);
  EXPECT_EQ(headlight->position, scene.camera.from);
}

TEST_F(SceneMistakes, AnObjSceneKeepsTheObjErrors) {
  const fs::path file = write("broken.obj", "v 0 0 0\nv 1 0 0\nf 1 2 7\n");
  try {
    loadScene(file, warnings);
    ADD_FAILURE() << "broken.obj loaded";
  } catch (const InputError& e) {
    EXPECT_CONTAINS(e.what(), file.string() + ": unnamed shape, face 1: vertex index 7");
  }
}

// ---------------------------------------------------------------- nothing lights the scene

TEST_F(SceneMistakes, ASceneWithoutLightOrEmissionIsWarnedAbout) {
  const fs::path file = write("dark.json", R"({"camera": {"from": [1, 2, 3]},
    "materials": {"glow": {"emission": [1, 1, 1]}},
    "objects": [{"type": "sphere"}]})");  // "glow" is defined but no object uses it
  const Scene scene = loadScene(file, warnings);
  EXPECT_FALSE(hasLightSource(scene));
  const auto warning = unlitSceneWarning(scene, file);
  ASSERT_TRUE(warning.has_value());
  EXPECT_EQ(*warning,
            file.string() +
                ": no light: the scene has no \"lights\" entry and no object with an emissive "
                "material, so only the ambient term and the background show; add a \"lights\" "
                "entry such as {\"type\": \"point\", \"position\": [1, 2, 3]} (a light at the "
                "camera)");
}

// The suggested light is where the file puts the camera, re-centring or not.
TEST_F(SceneMistakes, TheSuggestedLightIsAtTheCameraAsWritten) {
  const fs::path file = write("far.json", R"({"camera": {"from": [1000, 0, 5], "to": [1000, 0, 0]},
    "objects": [{"type": "sphere", "center": [1000, 0, 0]}]})");
  const Scene scene = loadScene(file, warnings);
  ASSERT_NE(scene.origin.x, 0.0);  // re-centred on the camera
  EXPECT_CONTAINS(unlitSceneWarning(scene, file).value_or(""), "\"position\": [1000, 0, 5]}");
}

TEST_F(SceneMistakes, ALightOrAnEmissiveObjectSilencesTheWarning) {
  const Scene whitted = loadScene("scenes/whitted.json", warnings);
  EXPECT_TRUE(hasLightSource(whitted));
  EXPECT_FALSE(unlitSceneWarning(whitted, "scenes/whitted.json").has_value());
  for (const char* type : {"sphere", "box", "cylinder", "plane"}) {
    const fs::path file = write("glow.json", R"({"materials": {"glow": {"emission": [0, 0.5, 0]}},
      "objects": [{"type": "sphere"}, {"type": ")" +
                                                 std::string(type) + R"(", "material": "glow"}]})");
    const Scene scene = loadScene(file, warnings);
    EXPECT_TRUE(hasLightSource(scene)) << type;
    EXPECT_FALSE(unlitSceneWarning(scene, file).has_value()) << type;
  }
  const fs::path mesh = write("lamp.json", R"({"materials": {"glow": {"emission": [2, 2, 2]}},
    "objects": [{"type": "triangles", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
                 "indices": [[0, 1, 2]], "material": "glow"}]})");
  EXPECT_TRUE(hasLightSource(loadScene(mesh, warnings)));
}

}  // namespace
