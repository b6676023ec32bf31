// Every ray handed to a backend lies in Embree's range (ray_range.h): the check itself, the
// cameras and default framings the loaders refuse, and the spawned rays that are cut or dropped.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "camera.h"
#include "camera_frame.h"
#include "gltf_loader.h"
#include "input_error.h"
#include "make_intersector.h"
#include "model_framing.h"
#include "ray.h"
#include "renderer.h"
#include "scene_loader.h"
#include "spawn_ray.h"

namespace {

namespace fs = std::filesystem;

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

#define EXPECT_CONTAINS(text, part)                          \
  EXPECT_NE(std::string(text).find(part), std::string::npos) \
      << "expected to find: " << (part) << "\n in: " << (text)

TEST(RayRange, TheRuleIsEmbreesBoundAndANonZeroDirection) {
  EXPECT_TRUE(rt::isTraceable(rt::Ray{}));
  EXPECT_TRUE(rt::isTraceable(rt::Ray{glm::vec3(1.844e18f), glm::vec3(-1.844e18f), kInf}));
  const float over = std::nextafter(rt::kMaxRayComponent, kInf);  // the next float above
  for (int c = 0; c < 3; ++c)
    for (const float bad : {over, -over, kInf, -kInf, kNaN}) {
      rt::Ray origin, direction;
      origin.origin[c] = bad;
      direction.direction[c] = bad;
      EXPECT_FALSE(rt::isTraceable(origin)) << c << " " << bad;
      EXPECT_FALSE(rt::isTraceable(direction)) << c << " " << bad;
    }
  EXPECT_FALSE(rt::isTraceable(rt::Ray{glm::vec3(0.0f), glm::vec3(0.0f)}));
  EXPECT_FALSE(rt::isTraceable(rt::Ray{glm::vec3(0.0f), glm::vec3(0, 0, 1), kNaN}));
  EXPECT_FALSE(rt::isTraceable(rt::Ray{glm::vec3(0.0f), glm::vec3(0, 0, 1), -1.0f}));
}

TEST(RayRange, AnUntraceableRayIsDroppedToAnEmptySegment) {
  const rt::Ray dropped = rt::traceableOrDropped(rt::Ray{glm::vec3(kNaN), glm::vec3(0, 0, 1)});
  EXPECT_TRUE(rt::isTraceable(dropped));
  EXPECT_EQ(dropped.tMax, 0.0f);
  const rt::Ray kept{glm::vec3(1, 2, 3), glm::vec3(0, 1, 0), 4.0f};
  const rt::Ray same = rt::traceableOrDropped(kept);
  EXPECT_EQ(same.origin, kept.origin);
  EXPECT_EQ(same.direction, kept.direction);
  EXPECT_EQ(same.tMax, kept.tMax);
}

// A surface point as a hit gives it: on the plane z = z0 facing +z.
rt::SurfaceInteraction pointAt(const glm::vec3& p) {
  rt::SurfaceInteraction si;
  si.p = p;
  si.pError = glm::abs(p) * 1e-6f;
  si.ng = si.ns = {0, 0, 1};
  return si;
}

TEST(SpawnRay, AShadowRayAcrossTwiceTheRangeIsHalvedAndStillReachesItsLight) {
  const rt::WhittedSettings settings;
  const glm::vec3 from(-1.8e18f, -1.8e18f, 0), light(1.8e18f, 1.8e18f, 1e18f);
  const rt::SurfaceInteraction si = pointAt(from);
  const rt::Ray ray = rt::spawnRayTo(si, glm::normalize(light - from), light, settings);
  ASSERT_TRUE(rt::isTraceable(ray));
  EXPECT_EQ(ray.tMax, 2.0f);
  // Halving is exact: twice the direction is the offset to the light as the unhalved ray has it.
  EXPECT_EQ(2.0f * ray.direction, light - ray.origin);
  // A near light keeps t = 1.
  const rt::Ray near = rt::spawnRayTo(pointAt({0, 0, 0}), {0, 0, 1}, {0, 0, 5}, settings);
  EXPECT_EQ(near.tMax, 1.0f);
}

TEST(SpawnRay, ARayFromAHitBeyondTheRangeIsDropped) {
  const rt::WhittedSettings settings;
  for (const float far : {2e18f, 1e30f, kInf}) {
    const rt::SurfaceInteraction si = pointAt({far, 0, -1});
    const rt::Ray reflected = rt::spawnRay(si, {0, 0, 1}, settings);
    EXPECT_TRUE(rt::isTraceable(reflected));
    EXPECT_EQ(reflected.tMax, 0.0f) << far;
    const rt::Ray shadow = rt::spawnRayTo(si, {0, 0, 1}, {0, 0, 5}, settings);
    EXPECT_TRUE(rt::isTraceable(shadow));
    EXPECT_EQ(shadow.tMax, 0.0f) << far;
  }
}

rt::Camera orthographic(float height) {
  rt::Camera c;
  c.projection = rt::Projection::Orthographic;
  c.orthoHeight = height;
  return c;
}

// Every pixel centre and corner ray of `camera` is traceable.
void expectEveryRayTraceable(const rt::Camera& camera, int width, int height) {
  const rt::PinholeCamera pinhole(camera, width, height);
  for (const double x : {0.0, 0.5, double(width) / 2, double(width)})
    for (const double y : {0.0, 0.5, double(height) / 2, double(height)}) {
      const rt::Ray ray = pinhole.ray(x, y);
      EXPECT_TRUE(rt::isTraceable(ray)) << x << "," << y;
      EXPECT_EQ(ray.tMax, kInf) << "dropped at " << x << "," << y;
    }
}

TEST(CameraRange, AnOrthographicViewReachingBeyondTheRangeIsRefused) {
  // 3e18 high at 32x24: 4e18 wide, the corner rays start 2e18 out.
  const auto problem = rt::cameraRayProblem(orthographic(3e18f), 32, 24);
  ASSERT_TRUE(problem);
  EXPECT_CONTAINS(*problem, "orthographic view");
  EXPECT_THROW(rt::PinholeCamera(orthographic(3e18f), 32, 24), rt::InputError);
  // Just inside: 2.7e18 high at 1x1 reaches 1.35e18 + 1.35e18·... per axis, below 1.844e18.
  EXPECT_FALSE(rt::cameraRayProblem(orthographic(2.7e18f), 1, 1));
  expectEveryRayTraceable(orthographic(2.7e18f), 1, 1);
}

TEST(CameraRange, AWiderImageCanTakeAnOrthographicViewOutOfRange) {
  // Fine at the file's 32x24, refused at a command line's 32768x1 (32768 times as wide).
  EXPECT_FALSE(rt::cameraRayProblem(orthographic(2e14f), 32, 24));
  expectEveryRayTraceable(orthographic(2e14f), 32, 24);
  EXPECT_TRUE(rt::cameraRayProblem(orthographic(2e14f), 32768, 1));
  EXPECT_THROW(rt::PinholeCamera(orthographic(2e14f), 32768, 1), rt::InputError);
}

TEST(CameraRange, AnUpThatIsTheViewDirectionInFloatIsRefused) {
  rt::Camera c;
  c.from = {0, 0, 5};
  c.to = {0, 0, 4};
  c.up = glm::vec3(glm::dvec3(0, 1e-46, -1));  // 1e-46 rounds to 0 in float: up = forward
  const auto problem = rt::cameraRayProblem(c, 8, 6);
  ASSERT_TRUE(problem);
  EXPECT_CONTAINS(*problem, "parallel");
  c.up = glm::vec3(glm::dvec3(0, 1e-39, -1));  // a float denormal: a sideways axis remains
  EXPECT_FALSE(rt::cameraRayProblem(c, 8, 6));
  expectEveryRayTraceable(c, 8, 6);
}

TEST(CameraRange, AnEyeBeyondTheRangeIsRefused) {
  rt::Camera c;
  c.from = {0, 0, 2e18f};
  c.to = {0, 0, 0};
  EXPECT_TRUE(rt::cameraRayProblem(c, 8, 6));
  c.from = {0, 0, 1.8e18f};
  EXPECT_FALSE(rt::cameraRayProblem(c, 8, 6));
  expectEveryRayTraceable(c, 8, 6);
}

// The corpus files that aborted in Embree: each is now bad input naming the file and the place.
std::string loadError(const std::string& name) {
  const fs::path file = fs::path(RT_SOURCE_DIR) / "tests/fuzz/corpus" / name;
  std::vector<std::string> warnings;
  try {
    if (file.extension() == ".json")
      rt::loadScene(file, warnings);
    else
      rt::loadGltf(file, warnings);
  } catch (const rt::InputError& e) {
    EXPECT_CONTAINS(e.what(), file.string());
    return e.what();
  }
  return "(no error)";
}

TEST(CameraRange, TheLoadersRefuseCamerasWhoseRaysLeaveTheRange) {
  EXPECT_CONTAINS(loadError("json/camera-orthographic-height-huge.json"), "/camera/height");
  EXPECT_CONTAINS(loadError("gltf/camera-orthographic-ymag-huge.gltf"),
                  "nodes[1]: the camera cameras[0]: the orthographic view");
  EXPECT_CONTAINS(loadError("gltf/camera-up-near-forward.gltf"),
                  "nodes[1]: the camera cameras[0]: up");
}

TEST(CameraRange, TheDefaultFramingOfFarGeometryIsRefused) {
  for (const char* name :
       {"gltf/framing-geometry-huge.gltf", "gltf/framing-node-scale-huge.gltf",
        "gltf/framing-node-translation-huge.gltf", "gltf/framing-node-matrix-huge.gltf"}) {
    const std::string error = loadError(name);
    EXPECT_CONTAINS(error, "the default framing (the file has no camera)");
    EXPECT_CONTAINS(error, "give the file a camera");
  }
}

// A small model far from the origin (where float's spacing is 1.6e10) is framed, every ray in
// range.
TEST(CameraRange, TheDefaultFramingOfASmallModelFarOutIsTraceable) {
  rt::Scene scene;
  rt::TriangleMesh mesh;
  mesh.positions.push_back({1e17f, 0, 0});
  mesh.positions.push_back({1e17f, 1, 0});
  mesh.positions.push_back({1e17f, 0, 1});
  mesh.triangles.push_back({0, 1, 2});
  scene.meshes.push_back(std::move(mesh));
  scene.image.width = 8;
  scene.image.height = 6;
  ASSERT_NO_THROW(rt::frameBuiltGeometry(scene, rt::kModelFovYDegrees, "far.obj"));
  EXPECT_NE(scene.camera.from, scene.camera.to);
  EXPECT_FALSE(rt::cameraRayProblem(scene.camera, 8, 6));
  expectEveryRayTraceable(scene.camera, 8, 6);
}

// The sphere at one end of the range is lit by the light at the other (its shadow rays halved),
// the same by both backends; the plane hits beyond the range render without their secondary
// rays (dropped), the same by both backends.
TEST(SpawnRay, CutAndDroppedRaysRenderTheSameOnEveryBackend) {
  for (const char* name : {"json/valid-light-across-twice-the-ray-range.json",
                           "json/valid-plane-hits-beyond-ray-range.json"}) {
    std::vector<std::string> warnings;
    const rt::Scene scene =
        rt::loadScene(fs::path(RT_SOURCE_DIR) / "tests/fuzz/corpus" / name, warnings);
    rt::BackendOptions embree, naive;
    naive.backend = rt::Backend::Naive;
    const rt::RenderResult a = rt::render(scene, *rt::makeIntersector(scene, embree));
    const rt::RenderResult b = rt::render(scene, *rt::makeIntersector(scene, naive));
    float lit = 0.0f;
    for (size_t i = 0; i < a.image.pixels.size(); ++i) {
      EXPECT_NEAR(a.image.pixels[i].r, b.image.pixels[i].r, 1e-4f) << name << " pixel " << i;
      lit = std::max(lit, a.image.pixels[i].r);
    }
    EXPECT_GT(lit, 0.1f) << name;
  }
}

// At the command line: every trigger exits 2 with its located message and writes no image; a
// command-line size that widens an orthographic view out of range is refused the same way; the
// scenes whose rays were cut or dropped render.
struct RtResult {
  int status;
  std::string err;
};

RtResult runRt(const std::string& args, const fs::path& dir) {
  const fs::path err = dir / "stderr.txt";
  const int raw =
      std::system((std::string(RT_BINARY) + " " + args + " >/dev/null 2>" + err.string()).c_str());
  std::ifstream in(err);
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1,
          std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>())};
}

TEST(CameraRange, TheCommandLineRefusesEachTriggerAndRendersTheCutRays) {
  const fs::path dir = fs::temp_directory_path() / ("rt_ray_range_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path corpus = fs::path(RT_SOURCE_DIR) / "tests/fuzz/corpus";
  const fs::path out = dir / "out.png";
  for (const char* name :
       {"json/camera-orthographic-height-huge.json", "gltf/camera-orthographic-ymag-huge.gltf",
        "gltf/camera-up-near-forward.gltf", "gltf/framing-geometry-huge.gltf",
        "gltf/framing-node-scale-huge.gltf", "gltf/framing-node-translation-huge.gltf",
        "gltf/framing-node-matrix-huge.gltf"}) {
    const RtResult r = runRt("render " + (corpus / name).string() + " -o " + out.string(), dir);
    EXPECT_EQ(r.status, 2) << name << ": " << r.err;
    EXPECT_CONTAINS(r.err, (corpus / name).string());
    EXPECT_FALSE(fs::exists(out)) << name;
  }
  // 2e14 high is fine at 32x24; 32768x1 makes it 6.6e18 wide (±3.3e18).
  const fs::path scene = dir / "orthographic.json";
  std::ofstream(scene) << R"({"image": {"width": 32, "height": 24}, "camera": {"projection":)"
                       << R"( "orthographic", "height": 2e14}, "objects": [{"type": "sphere"}]})";
  EXPECT_EQ(runRt("render " + scene.string() + " -o " + out.string(), dir).status, 0);
  fs::remove(out);
  const RtResult wide =
      runRt("render " + scene.string() + " --width 32768 --height 1 -o " + out.string(), dir);
  EXPECT_EQ(wide.status, 2) << wide.err;
  EXPECT_CONTAINS(wide.err, "the camera: the orthographic view");
  EXPECT_FALSE(fs::exists(out));
  for (const char* name : {"json/valid-plane-hits-beyond-ray-range.json",
                           "json/valid-light-across-twice-the-ray-range.json"})
    for (const char* packets : {"on", "off"}) {
      const RtResult r = runRt(
          "render " + (corpus / name).string() + " --packets " + packets + " -o " + out.string(),
          dir);
      EXPECT_EQ(r.status, 0) << name << ": " << r.err;
    }
  fs::remove_all(dir);
}

}  // namespace
