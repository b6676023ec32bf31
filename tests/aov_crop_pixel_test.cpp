// AOV channels, --crop and --pixel, through the library and the binary.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <gtest/gtest.h>

#include "embree_intersector.h"
#include "gltf_builder.h"
#include "renderer.h"
#include "scene_loader.h"

namespace fs = std::filesystem;
using glm::vec3;

namespace {

class Flags : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("rt_flags_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }

  int run(const std::string& args, std::string* out = nullptr) {
    const fs::path file = dir_ / "out.txt";
    const int raw =
        std::system((std::string(RT_BINARY) + " " + args + " >" + file.string() + " 2>&1").c_str());
    if (out) {
      std::ifstream in(file);
      std::stringstream s;
      s << in.rdbuf();
      *out = s.str();
    }
    return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  }

  fs::path dir_;
};

rt::Scene load(const fs::path& file) {
  std::vector<std::string> warnings;
  return rt::loadScene(file, warnings);
}

}  // namespace

// A 3×3 view of a unit sphere 5 away: the centre pixel hits it head on at distance 4, the corners
// (15.4° off axis, beyond the sphere's 11.5°) see nothing.
TEST_F(Flags, AovChannelsHoldTheFirstHit) {
  const fs::path scene = write("aov.json", R"({"image": {"width": 3, "height": 3},
      "materials": {"blue": {"diffuse": [0.1, 0.2, 0.7]}},
      "objects": [{"type": "plane", "point": [0, 0, -100], "normal": [1, 0, 0]},
                  {"type": "sphere", "material": "blue"}]})");
  const fs::path exr = dir_ / "aov.exr";
  std::string out;
  ASSERT_EQ(
      run("render " + scene.string() + " --quiet --aov z,n,albedo,id -o " + exr.string(), &out), 0)
      << out;

  Imf::InputFile file(exr.c_str());
  for (const char* name :
       {"R", "G", "B", "Z", "N.X", "N.Y", "N.Z", "albedo.R", "albedo.G", "albedo.B", "id"})
    EXPECT_NE(file.header().channels().findChannel(name), nullptr) << name;
  EXPECT_EQ(file.header().channels().findChannel("id")->type, Imf::UINT);
  float z[9], nx[9], ny[9], nz[9], ar[9], ag[9], ab[9];
  unsigned id[9];
  Imf::FrameBuffer fb;
  const auto slice = [&](const char* name, float* data) {
    fb.insert(name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(data), sizeof(float),
                               3 * sizeof(float)));
  };
  slice("Z", z), slice("N.X", nx), slice("N.Y", ny), slice("N.Z", nz);
  slice("albedo.R", ar), slice("albedo.G", ag), slice("albedo.B", ab);
  fb.insert("id", Imf::Slice(Imf::UINT, reinterpret_cast<char*>(id), sizeof(unsigned),
                             3 * sizeof(unsigned)));
  file.setFrameBuffer(fb);
  file.readPixels(0, 2);

  EXPECT_NEAR(z[4], 4.0f, 1e-5f);
  EXPECT_NEAR(nx[4], 0.0f, 1e-6f);
  EXPECT_NEAR(ny[4], 0.0f, 1e-6f);
  EXPECT_NEAR(nz[4], 1.0f, 1e-6f);
  EXPECT_FLOAT_EQ(ar[4], 0.1f);
  EXPECT_FLOAT_EQ(ag[4], 0.2f);
  EXPECT_FLOAT_EQ(ab[4], 0.7f);
  EXPECT_EQ(id[4], 1u);  // the sphere is the second object
  EXPECT_TRUE(std::isinf(z[0]) && z[0] > 0);
  EXPECT_EQ(id[0], 0xffffffffu);
  EXPECT_EQ(nx[0], 0.0f);
  EXPECT_EQ(ar[0], 0.0f);
}

TEST_F(Flags, AovRaysAreNotCountedAsCameraRays) {
  const fs::path scene =
      write("s.json", R"({"image": {"width": 8, "height": 4}, "objects": [{"type": "sphere"}]})");
  std::string out;
  ASSERT_EQ(
      run("render " + scene.string() + " --quiet --aov z,id -o " + (dir_ / "a.exr").string(), &out),
      0)
      << out;
  EXPECT_NE(out.find("32 camera"), std::string::npos) << out;
}

TEST_F(Flags, CropKeepsTheFullRendersPixels) {
  for (auto aa : {rt::Antialiasing::Stratified, rt::Antialiasing::Adaptive}) {
    rt::Scene s = load(std::string(RT_SOURCE_DIR) + "/scenes/whitted.json");
    s.image.width = 64;
    s.image.height = 48;
    s.image.aa = aa;
    s.image.spp = 4;
    const rt::EmbreeIntersector intersector(s);
    const rt::Framebuffer full = rt::render(s, intersector).image;
    rt::RenderOptions options;
    options.crop = rt::PixelWindow{10, 5, 41, 30};  // across tile boundaries
    const rt::Framebuffer crop = rt::render(s, intersector, options).image;
    int inside = 0, mismatched = 0, litOutside = 0;
    for (int y = 0; y < 48; ++y)
      for (int x = 0; x < 64; ++x) {
        const bool in = x >= 10 && x < 41 && y >= 5 && y < 30;
        if (in) {
          ++inside;
          mismatched += std::memcmp(&full.at(x, y), &crop.at(x, y), sizeof(rt::Color)) != 0;
        } else {
          litOutside += crop.at(x, y) != rt::Color(0.0f);
        }
      }
    EXPECT_EQ(inside, 31 * 25);
    EXPECT_EQ(mismatched, 0);
    EXPECT_EQ(litOutside, 0);
  }
}

TEST_F(Flags, BadCropAndPixelExitTwo) {
  const fs::path scene = write("s.json", R"({"image": {"width": 8, "height": 4}})");
  const std::string o = " --quiet -o " + (dir_ / "x.png").string();
  EXPECT_EQ(run("render " + scene.string() + o + " --crop 0,0,9,4"), 2);
  EXPECT_EQ(run("render " + scene.string() + o + " --crop 3,0,3,4"), 2);
  EXPECT_EQ(run("render " + scene.string() + o + " --crop 1,2,3"), 2);
  EXPECT_EQ(run("render " + scene.string() + o + " --pixel 8,0"), 2);
  EXPECT_EQ(run("render " + scene.string() + o + " --pixel a,b"), 2);
  EXPECT_EQ(run("render " + scene.string() + o + " --aov z,depth"), 2);
  EXPECT_EQ(run("render " + scene.string() + o + " --aov ''"), 2);
  EXPECT_EQ(run("render " + scene.string() + o + " --crop ' 1,0,8,4'"), 2);
  EXPECT_EQ(run("render " + scene.string() + o + " --crop +1,0,8,4"), 2);
  // -o given: --pixel writes no image
  EXPECT_EQ(run("render " + scene.string() + o + " --pixel 1,1"), 2);
  EXPECT_FALSE(fs::exists(dir_ / "x.png"));
  EXPECT_EQ(run("render " + scene.string() + o + " --crop 0,0,8,4"), 0);
}

// A glass sphere in front of a mirror, seen head on: the camera ray enters the glass, and the
// tree below it is predicted by hand (max_depth 2, no lights).
TEST_F(Flags, PixelPrintsThePredictedRayTree) {
  const fs::path scene = write("tree.json", R"({"image": {"width": 1, "height": 1},
      "render": {"max_depth": 2},
      "materials": {"mirror": {"diffuse": [0, 0, 0], "reflect": [0.8, 0.8, 0.8]},
                    "glass": {"diffuse": [0, 0, 0], "reflect": [0.1, 0.1, 0.1], "transmit": [0.9, 0.9, 0.9]}},
      "objects": [{"type": "plane", "point": [0, 0, -3], "normal": [0, 0, 1], "material": "mirror"},
                  {"type": "sphere", "material": "glass"}]})");
  std::string out;
  ASSERT_EQ(run("render " + scene.string() + " --pixel 0,0", &out), 0) << out;
  std::vector<std::string> lines, warnings;  // the tree on stdout; stderr's warning apart
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);)
    (line.rfind("rt: warning: ", 0) == 0 ? warnings : lines).push_back(line);
  ASSERT_EQ(warnings.size(), 1u) << out;
  EXPECT_NE(warnings[0].find("tree.json: no light"), std::string::npos) << warnings[0];
  ASSERT_EQ(lines.size(), 6u) << out;
  EXPECT_NE(lines[0].find("pixel (0, 0)"), std::string::npos) << lines[0];
  EXPECT_EQ(lines[1].rfind("camera depth 0", 0), 0u) << lines[1];
  EXPECT_NE(lines[1].find("hits object 1 (sphere, material glass) at t = 4"), std::string::npos)
      << lines[1];
  EXPECT_EQ(lines[2].rfind("  reflection depth 1", 0), 0u) << lines[2];
  EXPECT_NE(lines[2].find("misses"), std::string::npos) << lines[2];
  EXPECT_NE(lines[2].find("weight (0.1, 0.1, 0.1)"), std::string::npos) << lines[2];
  EXPECT_EQ(lines[3].rfind("  refraction depth 1", 0), 0u) << lines[3];
  EXPECT_NE(lines[3].find("hits object 1 (sphere"), std::string::npos) << lines[3];
  EXPECT_EQ(lines[4].rfind("    reflection depth 2", 0), 0u) << lines[4];
  EXPECT_NE(lines[4].find("hits object 1 (sphere"), std::string::npos) << lines[4];
  EXPECT_EQ(lines[5].rfind("    refraction depth 2", 0), 0u) << lines[5];
  EXPECT_NE(lines[5].find("hits object 0 (plane, material mirror) at t = 2"), std::string::npos)
      << lines[5];
  EXPECT_NE(lines[5].find("weight (0.81, 0.81, 0.81)"), std::string::npos) << lines[5];
  EXPECT_FALSE(fs::exists("out/tree.png"));  // --pixel writes no image
}

// The three numbers printed after `label` in a line ("(a, b, c)"), or NaNs.
glm::dvec3 tripleAfter(const std::string& line, const std::string& label) {
  glm::dvec3 v(std::nan(""));
  const size_t at = line.find(label + " (");
  if (at != std::string::npos)
    std::sscanf(line.c_str() + at + label.size(), " (%lf, %lf, %lf)", &v.x, &v.y, &v.z);
  return v;
}

// A lit floor point seen head on with three lights: one behind an opaque sphere, one in the open,
// one behind a glass sphere (k_t 0.5, crossed twice). Each shadow line says what its ray met and
// what it gave: k_d·N·L = 0.5·cos 45° from the open light, a quarter of that through the glass.
TEST_F(Flags, PixelPrintsEachShadowRayWithItsLight) {
  const fs::path scene = write("lit.json", R"({"image": {"width": 1, "height": 1},
      "materials": {"matte": {"diffuse": [0.5, 0.5, 0.5]},
                    "glass": {"diffuse": [0, 0, 0], "transmit": [0.5, 0.5, 0.5]}},
      "lights": [{"type": "point", "position": [3, 0, 3]},
                 {"type": "point", "position": [0, 3, 3]},
                 {"type": "point", "position": [-3, 0, 3]}],
      "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "material": "matte"},
                  {"type": "sphere", "center": [1.5, 0, 1.5], "radius": 0.5},
                  {"type": "sphere", "center": [-1.5, 0, 1.5], "radius": 0.5, "material": "glass"}]})");
  std::string out;
  ASSERT_EQ(run("render " + scene.string() + " --pixel 0,0", &out), 0) << out;
  std::vector<std::string> lines;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 5u) << out;
  const double open = 0.5 * std::sqrt(0.5), glass = 0.25 * open;
  // Printed with 6 significant digits (%.6g: up to 5e-6 relative) from float shading (1e-7).
  const auto expectTriple = [](const glm::dvec3& got, double want, const std::string& line) {
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], want, 6e-6 * want + 1e-12) << line;
  };
  EXPECT_NE(lines[0].find("from 4 rays"), std::string::npos) << lines[0];
  expectTriple(tripleAfter(lines[0], "pixel (0, 0) ="), open + glass, lines[0]);
  EXPECT_NE(lines[1].find("hits object 0 (plane, material matte) at t = 5"), std::string::npos)
      << lines[1];
  // Shadow rays sit one level below their hit, in light order; each runs to its light at t = 1.
  for (size_t i = 2; i < 5; ++i) EXPECT_EQ(lines[i].rfind("  shadow depth 0", 0), 0u) << lines[i];
  EXPECT_NE(lines[2].find("d (3, 0, 3) to light 0: blocked"), std::string::npos) << lines[2];
  expectTriple(tripleAfter(lines[2], "contributes"), 0.0, lines[2]);
  EXPECT_NE(lines[3].find("d (0, 3, 3) to light 1: transmittance (1, 1, 1)"), std::string::npos)
      << lines[3];
  expectTriple(tripleAfter(lines[3], "contributes"), open, lines[3]);
  EXPECT_NE(lines[4].find("d (-3, 0, 3) to light 2:"), std::string::npos) << lines[4];
  expectTriple(tripleAfter(lines[4], "transmittance"), 0.25, lines[4]);
  expectTriple(tripleAfter(lines[4], "contributes"), glass, lines[4]);
}

TEST_F(Flags, PixelOutsideTheImageNamesTheImageSize) {
  const fs::path scene = write("s.json", R"({"image": {"width": 8, "height": 4}})");
  std::string out;
  EXPECT_EQ(run("render " + scene.string() + " --pixel 3,4", &out), 2);
  EXPECT_NE(out.find("--pixel: (3,4) is outside the 8x4 image"), std::string::npos) << out;
  EXPECT_EQ(run("render " + scene.string() + " --pixel 3,3", &out), 0) << out;  // the last row
}

// --eye-light's tree is its one camera ray: a floor seen head on gives k_d·|N·D| = k_d.
TEST_F(Flags, PixelWithEyeLightPrintsTheCameraRayAlone) {
  const fs::path scene = write("eye.json", R"({"image": {"width": 1, "height": 1},
      "materials": {"matte": {"diffuse": [0.5, 0.25, 1]}},
      "lights": [{"type": "point", "position": [0, 3, 3]}],
      "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "material": "matte"}]})");
  std::string out;
  ASSERT_EQ(run("render " + scene.string() + " --pixel 0,0 --eye-light", &out), 0) << out;
  std::vector<std::string> lines;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 2u) << out;
  EXPECT_EQ(lines[0], "pixel (0, 0) = (0.5, 0.25, 1) from 1 rays");
  EXPECT_EQ(lines[1].rfind("camera depth 0", 0), 0u) << lines[1];
  EXPECT_NE(lines[1].find("hits object 0 (plane, material matte) at t = 5"), std::string::npos)
      << lines[1];
  EXPECT_NE(lines[1].find("contributes (0.5, 0.25, 1)"), std::string::npos) << lines[1];
}

// The tree names each kind of shape by its kind, its object id (its place in "objects") and its
// material. The camera ray (straight down −z from the default camera at z = 5) meets the front
// face of a box at z = 1 (t = 4); its shadow ray to the light at (0, 3, 4) crosses a thin
// cylinder along x through (0, 1.5, 2.5), which blocks it. A second cylinder across the camera
// ray, its side at z = 2, is met first (t = 3).
TEST_F(Flags, PixelNamesCylindersAndBoxes) {
  const auto treeOf = [&](const std::string& name, const std::string& objects) {
    const fs::path scene = write(name, R"({"image": {"width": 1, "height": 1},
        "materials": {"red": {"diffuse": [1, 0, 0]}},
        "lights": [{"type": "point", "position": [0, 3, 4]}],
        "objects": [)" + objects + "]}");
    std::string out;
    EXPECT_EQ(run("render " + scene.string() + " --pixel 0,0", &out), 0) << out;
    return out;
  };
  const std::string box = R"({"type": "box", "min": [-1, -1, -1], "max": [1, 1, 1]}, )";
  const std::string blocker = R"({"type": "cylinder", "base": [-1, 1.5, 2.5],
      "top": [1, 1.5, 2.5], "radius": 0.3})";
  const std::string shadowed = treeOf("shadowed.json", box + blocker);
  EXPECT_NE(shadowed.find("hits object 0 (box, material default) at t = 4"), std::string::npos)
      << shadowed;
  EXPECT_NE(shadowed.find("to light 0: blocked"), std::string::npos) << shadowed;
  const std::string across = treeOf("across.json", box + R"({"type": "cylinder",
      "base": [-1, 0, 1.5], "top": [1, 0, 1.5], "radius": 0.5, "material": "red"})");
  EXPECT_NE(across.find("hits object 1 (cylinder, material red) at t = 3"), std::string::npos)
      << across;
}

// A glTF mesh placed by two nodes is instanced: the tree names the placement the ray hit.
TEST_F(Flags, PixelNamesTheMeshInstanceItHits) {
  rt::test::Builder b;
  b.single({{"attributes", {{"POSITION", b.positions({-1, -1, 0, 1, -1, 0, 0, 1, 0})}}}});
  b.doc["nodes"].push_back({{"mesh", 0}, {"translation", {0, 0, -2}}});
  b.doc["nodes"].push_back({{"camera", 0}, {"translation", {0, 0, 5}}});
  b.doc["cameras"] = rt::test::Json::array(
      {{{"type", "perspective"}, {"perspective", {{"yfov", 0.5}, {"znear", 0.1}}}}});
  b.doc["scenes"][0]["nodes"] = {0, 1, 2};
  const fs::path gltf = dir_ / "two.gltf";
  fs::rename(b.write("pixel_instances"), gltf);
  std::string out;
  ASSERT_EQ(run("render " + gltf.string() + " --width 1 --height 1 --pixel 0,0", &out), 0) << out;
  // Object ids follow the placements: node 0's triangle (id 0) is the nearer, at t = 5.
  EXPECT_NE(out.find("hits object 0 (mesh instance, material glTF default) at t = 5"),
            std::string::npos)
      << out;
}
