// The Embree backend's own scene handle (bench/ traces rays through it with bare Embree calls)
// and Embree's errors turned into exceptions with Embree's message.
#include <sys/resource.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>

#include <embree3/rtcore.h>
#include <gtest/gtest.h>

#include "embree_intersector.h"
#include "scene_builder.h"

namespace {

using namespace rt;
using rt::test::SceneBuilder;

// Two triangles of a unit square at z = −2 (mesh 0) and a sphere (user geometry) beside it.
rt::Scene squareAndSphere() {
  SceneBuilder b;
  TriangleMesh square;
  square.name = "square";
  square.positions = {glm::vec3(-1, -1, -2), glm::vec3(1, -1, -2), glm::vec3(1, 1, -2),
                      glm::vec3(-1, 1, -2)};
  square.triangles = {glm::uvec3(0, 1, 2), glm::uvec3(0, 2, 3)};
  b.mesh(square);
  b.sphere({4, 0, -2}, 1.0f);
  return b.build();
}

// The handle is the committed scene the backend traces: its bounds are the geometry's, and a
// bare rtcIntersect1 finds what intersect() finds. The lone sphere is kept in the BVH here
// (analyticLoopUpTo 0); by default it is looped beside it, and the scene is the square's alone.
TEST(EmbreeNativeScene, IsTheCommittedSceneTheBackendTraces) {
  const rt::Scene s = squareAndSphere();
  {
    const EmbreeIntersector looped(s);
    RTCBounds bounds;
    rtcGetSceneBounds(static_cast<RTCScene>(looped.nativeScene()), &bounds);
    EXPECT_EQ(bounds.upper_x, 1.0f);  // the square's edge: no sphere at x = 3..5
    Hit hit;
    EXPECT_TRUE(looped.intersect(Ray{{4.0f, 0.1f, 0}, {0, 0, -1}}, hit));  // beside the BVH
    EXPECT_EQ(hit.kind, rt::ShapeKind::Sphere);
  }
  rt::EmbreeOptions inBvh;
  inBvh.analyticLoopUpTo = 0;
  const EmbreeIntersector embree(s, inBvh);
  const auto scene = static_cast<RTCScene>(embree.nativeScene());
  ASSERT_NE(scene, nullptr);
  RTCBounds bounds;
  rtcGetSceneBounds(scene, &bounds);
  // The square's box, and the sphere's, padded by about 1e-5 (analytic_shapes.h).
  EXPECT_EQ(bounds.lower_x, -1.0f);
  EXPECT_NEAR(bounds.upper_x, 5.0f, 1e-4f);
  EXPECT_NEAR(bounds.lower_z, -3.0f, 1e-4f);
  EXPECT_NEAR(bounds.upper_z, -1.0f, 1e-4f);
  for (const float x : {0.25f, -0.5f, 4.0f, 2.5f}) {
    SCOPED_TRACE(x);
    const Ray ray{{x, 0.1f, 0}, {0, 0, -1}};
    Hit hit;
    const bool found = embree.intersect(ray, hit);
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh{};
    rh.ray.org_x = ray.origin.x, rh.ray.org_y = ray.origin.y, rh.ray.org_z = ray.origin.z;
    rh.ray.dir_x = ray.direction.x, rh.ray.dir_y = ray.direction.y, rh.ray.dir_z = ray.direction.z;
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = ray.tMax;
    rh.ray.mask = ~0u;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &context, &rh);
    EXPECT_EQ(rh.hit.geomID != RTC_INVALID_GEOMETRY_ID, found);
    if (found) {
      EXPECT_EQ(rh.ray.tfar, hit.t);
    }
  }
}

// Peak virtual memory of this process now, from /proc (kB), or 0.
size_t virtualKilobytes() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmSize:", 0) == 0) return size_t(std::stoull(line.substr(7)));
  return 0;
}

// Builds the BVH of four million triangles under address-space limits that grow from 16 MiB
// above what the process holds, then exits: 0 with Embree's message once the device is created
// but the build fails, 1 when the build succeeds first, 2 when no limit could be set. Creating
// the device reserves address space of its own (threads, allocators), so the first limits may
// refuse it; a limit above the device and below the build is what the test looks for.
[[noreturn]] void buildUnderATightLimit() {
  SceneBuilder b;
  TriangleMesh mesh;
  mesh.name = "many";
  mesh.positions = {glm::vec3(0, 0, 0), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0)};
  mesh.triangles.assign(size_t(1) << 22, glm::uvec3(0, 1, 2));  // 48 MiB of indices
  b.mesh(mesh);
  const rt::Scene s = b.build();
  const size_t base = virtualKilobytes();
  for (size_t extra = 16 * 1024; extra <= 512 * 1024; extra *= 2) {
    const rlimit addressSpace{rlim_t(base + extra) * 1024, RLIM_INFINITY};
    if (setrlimit(RLIMIT_AS, &addressSpace) != 0) {
      std::fprintf(stderr, "setrlimit failed\n");
      std::exit(2);
    }
    try {
      const EmbreeIntersector embree(s, {.threads = 1});
      std::fprintf(stderr, "built under %zu MiB more\n", extra / 1024);
      std::exit(1);
    } catch (const std::runtime_error& e) {
      if (std::string(e.what()).rfind("cannot create the Embree device", 0) == 0) continue;
      std::fprintf(stderr, "%s\n", e.what());
      std::exit(0);
    }
  }
  std::fprintf(stderr, "no limit let the device be created\n");
  std::exit(2);
}

// The build fails inside Embree: the constructor throws Embree's first error ("Embree error 4",
// out of memory) instead of crashing or returning a half-built scene. In a fresh process (the
// threadsafe death test style), so the limit binds nothing else.
TEST(EmbreeDeviceDeathTest, AnErrorInsideEmbreeIsThrownWithEmbreesMessage) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer reserves far more address space than the limit allows";
#endif
  EXPECT_EXIT(buildUnderATightLimit(), ::testing::ExitedWithCode(0), "Embree error [0-9]+: ");
}

}  // namespace
