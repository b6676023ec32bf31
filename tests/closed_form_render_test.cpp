// End to end on float framebuffers: scenes whose pixels have a closed form.
#include <cmath>
#include <cstring>

#include <glm/geometric.hpp>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "camera.h"
#include "embree_intersector.h"
#include "float_error.h"
#include "image_output.h"
#include "renderer.h"
#include "scene_builder.h"
#include "scene_loader.h"
#include "surface_interaction.h"

using glm::vec3;
using rt::Color;
using rt::test::SceneBuilder;

namespace {

// An axis-aligned quad at height y spanning [−h, h]² in x and z, facing +y.
rt::TriangleMesh quad(float y, float h) {
  rt::TriangleMesh m;
  m.name = "quad";
  m.positions = {vec3(-h, y, -h), vec3(h, y, -h), vec3(h, y, h), vec3(-h, y, h)};
  m.triangles = {glm::uvec3(0, 2, 1), glm::uvec3(0, 3, 2)};
  return m;
}

Color renderPixel(const rt::Scene& scene, rt::RayCounters* counters = nullptr) {
  const rt::EmbreeIntersector intersector(scene);
  const rt::RenderResult result = rt::render(scene, intersector);
  if (counters) *counters = result.rays;
  return result.image.at(0, 0);
}

void expectRelative(const Color& got, const Color& want, float tolerance) {
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(got[i], want[i], tolerance * std::abs(want[i])) << "channel " << i;
}

// The feature scenes in scenes/tests, each with a pixel that has a closed form.
rt::Scene testScene(const std::string& name) {
  std::vector<std::string> warnings;
  rt::Scene scene = rt::loadScene(std::string(RT_SOURCE_DIR) + "/scenes/tests/" + name, warnings);
  EXPECT_TRUE(warnings.empty());
  return scene;
}

const rt::Material& material(const rt::Scene& s, const std::string& name) {
  for (size_t i = 0; i < s.materials.size(); ++i)
    if (s.materialNames[i] == name) return s.materials[i];
  ADD_FAILURE() << "no material " << name;
  return s.materials[0];
}

}  // namespace

TEST(Render, DiffuseSphereLitFromTheCamera) {
  const rt::Scene s = testScene("diffuse-sphere.json");
  const rt::Material& m = s.materials[0];
  const auto& light = std::get<rt::PointLight>(s.lights[0]);
  ASSERT_EQ(light.position, s.camera.from);
  // The hit is (0, 0, 1): N·L = 1, R·V = 1, d = 4, f = 1 / (a + 4b + 16c).
  const float f =
      1.0f / (light.attenuation.x + 4.0f * light.attenuation.y + 16.0f * light.attenuation.z);
  const Color expected =
      m.diffuse * s.render.ambient + f * light.intensity * (m.diffuse + m.specular);
  expectRelative(renderPixel(s), expected, 1e-5f);
}

TEST(Render, BlinnHighlightFollowsTheHalfVector) {
  // Seen head on (V = N), lit 60° off the normal: N·H = cos 30° = √3/2, so Blinn's term is
  // (3/4)^(n/2) = 81/256 at n = 8, where Phong's R·V = cos 60° gives 1/2^8; no diffuse, no ambient.
  rt::Scene s = testScene("blinn-highlight.json");
  ASSERT_EQ(s.render.specularModel, rt::SpecularModel::Blinn);
  const rt::Material& m = material(s, "gloss");
  ASSERT_EQ(m.shininess, 8.0f);
  const Color intensity = std::get<rt::DirectionalLight>(s.lights[0]).intensity;
  // Float: the half vector and its cosine carry a few roundings (1e-7), ×8 in the power.
  expectRelative(renderPixel(s), (81.0f / 256.0f) * m.specular * intensity, 1e-5f);
  s.render.specularModel = rt::SpecularModel::Phong;
  expectRelative(renderPixel(s), (1.0f / 256.0f) * m.specular * intensity, 1e-5f);
}

TEST(Render, BehindAnOpaqueBlockerIsExactlyAmbient) {
  const rt::Scene s = testScene("opaque-shadow.json");
  const Color ambientOnly = material(s, "floor").diffuse * s.render.ambient;
  EXPECT_EQ(renderPixel(s), ambientOnly);
  // And the same point without the blocker is lit: the assertion above can fail.
  EXPECT_GT(renderPixel(testScene("unshadowed-floor.json")).x, ambientOnly.x + 0.1f);
}

TEST(Render, TranslucentQuadPassesItsTransmittance) {
  const rt::Scene open = testScene("unshadowed-floor.json");
  const Color ambient = material(open, "floor").diffuse * open.render.ambient;
  const Color direct = renderPixel(open) - ambient;
  const rt::Scene s = testScene("translucent-quad.json");
  ASSERT_EQ(s.meshes.size(), 1u);
  expectRelative(renderPixel(s) - ambient, material(s, "glass").transmit * direct, 1e-5f);
}

TEST(Render, TranslucentSphereIsCrossedTwice) {
  const rt::Scene open = testScene("unshadowed-floor.json");
  const Color ambient = material(open, "floor").diffuse * open.render.ambient;
  const Color direct = renderPixel(open) - ambient;
  const rt::Scene s = testScene("translucent-sphere.json");
  const Color kt = material(s, "glass").transmit;
  expectRelative(renderPixel(s) - ambient, kt * kt * direct, 1e-5f);
}

TEST(Render, MirrorShowsAnEmissiveObjectTimesItsReflectance) {
  const rt::Scene s = testScene("mirror.json");  // the glowing sphere is behind the camera
  expectRelative(renderPixel(s), material(s, "mirror").reflect * material(s, "glow").emission,
                 1e-6f);
}

TEST(Render, TotalInternalReflectionIsCutAtMaxDepth) {
  // Inside a glass sphere, 0.9 from its centre, looking along a chord: sin θ_i = 0.9 > 1/1.5
  // at every bounce, so the ray never leaves.
  const rt::Scene s = testScene("total-internal-reflection.json");
  const int depth = s.render.maxDepth;
  rt::RayCounters counters;
  const Color pixel = renderPixel(s, &counters);
  EXPECT_EQ(counters.refraction, 0u);
  EXPECT_EQ(counters.reflection, uint64_t(depth));  // depths 1..max, each with weight k_r + k_t = 1
  EXPECT_EQ(counters.cutByDepth, 1u);               // the one past max_depth
  EXPECT_EQ(counters.cutByWeight, 0u);
  ASSERT_TRUE(std::isfinite(pixel.x) && std::isfinite(pixel.y) && std::isfinite(pixel.z));
  const Color ka = *material(s, "glass").ambient;
  expectRelative(pixel, float(depth + 1) * ka * s.render.ambient, 1e-5f);  // k_a·I_a at every hit
}

TEST(Render, MeshSceneLoadsItsObjAndShadesIt) {
  const rt::Scene s = testScene("mesh.json");
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.meshes[0].triangles.size(), 20u);
  const rt::EmbreeIntersector intersector(s);
  const rt::RenderResult r = rt::render(s, intersector);
  // The icosahedron fills the centre; the corners see the black background.
  EXPECT_GT(r.image.at(32, 24).x, 0.2f);
  EXPECT_EQ(r.image.at(0, 0), Color(0.0f));
}

TEST(Render, MinWeightCutsDimPaths) {
  SceneBuilder b(1, 1);
  rt::Material mirror;
  mirror.reflect = Color(0.1f);
  b.material("mirror", mirror);
  b.plane(vec3(0, 0, -1), vec3(0, 0, 1), "mirror");
  b.plane(vec3(0, 0, 6), vec3(0, 0, -1), "mirror");  // two facing mirrors
  b.render().minWeight = 0.005f;                     // weights 0.1, 0.01, then 0.001 is cut
  rt::RayCounters counters;
  renderPixel(b.build(), &counters);
  EXPECT_EQ(counters.reflection, 2u);
  EXPECT_EQ(counters.cutByWeight, 1u);
  EXPECT_EQ(counters.cutByDepth, 0u);
}

namespace {
rt::Framebuffer renderWithThreads(const rt::Scene& scene, int threads) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
  const rt::EmbreeIntersector intersector(scene);
  return rt::render(scene, intersector).image;
}

rt::Scene busyScene(int width, int height) {
  SceneBuilder b(width, height);
  b.camera().from = vec3(0, 2, 6);
  b.render().ambient = Color(0.05f);
  rt::Material floor;
  floor.checker = rt::Checker{Color(0.1f), 0.5f};
  floor.reflect = Color(0.2f);
  rt::Material glass;
  glass.diffuse = Color(0.0f);
  glass.transmit = Color(0.9f);
  glass.reflect = Color(0.1f);
  glass.specular = Color(0.5f);
  rt::Material mirror;
  mirror.reflect = Color(0.8f);
  mirror.diffuse = Color(0.1f);
  b.material("floor", floor);
  b.material("glass", glass);
  b.material("mirror", mirror);
  b.plane(vec3(0, -1, 0), vec3(0, 1, 0), "floor");
  b.sphere(vec3(-0.8f, 0, 0), 1.0f, "glass");
  b.sphere(vec3(1.2f, 0, -0.5f), 1.0f, "mirror");
  b.mesh(quad(1.8f, 0.6f), "glass");
  b.light(rt::PointLight{vec3(3, 5, 4), Color(1.0f), vec3(1, 0.05f, 0)});
  b.light(rt::DirectionalLight{glm::normalize(vec3(-1, -2, -1)), Color(0.5f)});
  return b.build();
}
}  // namespace

TEST(Render, OneAndTwoThreadsGiveIdenticalFramebuffers) {
  const rt::Scene s = busyScene(96, 72);
  const rt::Framebuffer one = renderWithThreads(s, 1);
  const rt::Framebuffer two = renderWithThreads(s, 2);
  ASSERT_EQ(one.pixels.size(), two.pixels.size());
  EXPECT_EQ(0,
            std::memcmp(one.pixels.data(), two.pixels.data(), one.pixels.size() * sizeof(Color)));
  // The scene is not trivially uniform, so equality says something.
  EXPECT_NE(one.at(10, 10), one.at(60, 50));
}

// A sphere resting on the floor, and the same scene moved by 1e5 on every axis: the error-bound
// offsets must keep lit pixels lit and the contact shadow dark.
namespace {
rt::Scene contactScene(float shift) {
  SceneBuilder b(160, 120);
  const vec3 o(shift);
  b.camera().from = o + vec3(0, 1.5f, 5);
  b.camera().to = o + vec3(0, 0.5f, 0);
  rt::Material matte;
  matte.diffuse = Color(0.8f);
  b.material("matte", matte);
  b.plane(o, vec3(0, 1, 0), "matte");
  b.sphere(o + vec3(0, 1, 0), 1.0f, "matte");
  b.light(rt::PointLight{o + vec3(1, 6, 2), Color(1.0f), vec3(1, 0, 0)});
  return b.build();
}
}  // namespace

TEST(Render, ContactShadowSurvivesAShiftTo1e5) {
  const rt::Scene near = contactScene(0.0f), far = contactScene(1e5f);
  const rt::EmbreeIntersector nearBackend(near), farBackend(far);
  const rt::Framebuffer a = rt::render(near, nearBackend).image,
                        b = rt::render(far, farBackend).image;
  const rt::PinholeCamera nearCamera(near.camera, 160, 120), farCamera(far.camera, 160, 120);
  const vec3 light = std::get<rt::PointLight>(far.lights[0]).position;
  int lit = 0, selfShadowed = 0, coreLit = 0, differing = 0, coreSize = 0;
  for (int y = 1; y < 119; ++y)
    for (int x = 1; x < 159; ++x) {
      // Self-shadowing: the shadow ray of a pixel lit at the origin, spawned in the moved scene,
      // hits the very surface it leaves.
      if (a.at(x, y).x > 0.0f) {
        const rt::Ray camera = farCamera.ray(x + 0.5, y + 0.5);
        rt::Hit hit;
        if (farBackend.intersect(camera, hit)) {
          const rt::SurfaceInteraction si = rt::surfaceInteraction(far, camera, hit);
          const vec3 toLight = glm::normalize(light - si.p);
          if (glm::dot(si.ng, toLight) > 0.0f) {
            ++lit;
            const vec3 origin = rt::offsetRayOrigin(si.p, si.pError, si.ng, toLight);
            rt::Hit blocker;
            if (farBackend.intersect(rt::Ray{origin, light - origin, 1.0f}, blocker) &&
                blocker.kind == hit.kind && blocker.shape == hit.shape)
              ++selfShadowed;
          }
        }
      }
      // The contact shadow's core: floor that is dark here and in all 8 neighbours.
      rt::Hit nearHit;
      bool core = nearBackend.intersect(nearCamera.ray(x + 0.5, y + 0.5), nearHit) &&
                  nearHit.kind == rt::ShapeKind::Plane;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) core = core && a.at(x + dx, y + dy).x == 0.0f;
      if (core) {
        ++coreSize;
        if (b.at(x, y).x != 0.0f) ++coreLit;
      }
    }
  for (size_t i = 0; i < a.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c)
      if (std::abs(int(rt::encodeSrgb8(a.pixels[i][c])) - int(rt::encodeSrgb8(b.pixels[i][c]))) >
          2) {
        ++differing;
        break;
      }
  EXPECT_GT(coreSize, 50);  // the scene has a real contact shadow to test
  EXPECT_GT(lit, 5000);
  EXPECT_EQ(selfShadowed, 0);
  EXPECT_EQ(coreLit, 0);
  EXPECT_LE(differing, int(0.02 * double(a.pixels.size()))) << differing << " pixels differ";
  std::printf("contact scene at 1e5: %d of %zu pixels differ by more than 2/255\n", differing,
              a.pixels.size());
}

TEST(Render, FresnelSplitsTransmissionAtNormalIncidence) {
  // A glass plane facing the camera, an emissive sphere behind the camera: the reflected share at
  // normal incidence is ((η − 1)/(η + 1))² = 0.04 of k_t; the transmitted ray sees black.
  for (auto model : {rt::shade::FresnelModel::Exact, rt::shade::FresnelModel::Schlick}) {
    SceneBuilder b(1, 1);
    rt::Material glass;
    glass.diffuse = Color(0.0f);
    glass.transmit = Color(1.0f);
    glass.fresnel = model;
    rt::Material glow;
    glow.diffuse = Color(0.0f);
    glow.emission = Color(2.0f, 3.0f, 4.0f);
    b.material("glass", glass);
    b.material("glow", glow);
    b.plane(vec3(0), vec3(0, 0, 1), "glass");
    b.sphere(vec3(0, 0, 10), 1.0f, "glow");
    expectRelative(renderPixel(b.build()), 0.04f * glow.emission, 1e-5f);
    // classic: k_r = 0 reflects nothing
    b.material("glass").fresnel = rt::shade::FresnelModel::None;
    EXPECT_EQ(renderPixel(b.build()), Color(0.0f));
  }
}

TEST(Render, AFixedEpsilonOffsetSelfShadowsAt1e5) {
  // The alternative the error-bound offset replaces: ε = 1e-4 is below one ULP at 1e5, so lit
  // surfaces shadow themselves (acne). The same comparison with the default offset finds none.
  const rt::Scene near = contactScene(0.0f);
  rt::Scene far = contactScene(1e5f);
  const rt::EmbreeIntersector nearBackend(near), farBackend(far);
  const rt::Framebuffer a = rt::render(near, nearBackend).image;
  const auto acne = [&](rt::RayOffset offset) {
    far.render.rayOffset = offset;  // a setting the backend does not read
    const rt::Framebuffer b = rt::render(far, farBackend).image;
    int count = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i)
      count += a.pixels[i].x > 0.05f && b.pixels[i].x == 0.0f;
    return count;
  };
  EXPECT_GT(acne(rt::RayOffset::Epsilon), 500);
  // silhouette pixels that moved with quantisation only
  EXPECT_LT(acne(rt::RayOffset::ErrorBound), 20);
}
