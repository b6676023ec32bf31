// Beer–Lambert absorption inside translucent objects (KHR_materials_volume): slabs, spheres and
// meshes of known thickness in front of a uniform background give attenuationColor^(d / D)
// exactly as the closed form says, for refracted rays and for shadow rays, on both backends; and
// the glTF and JSON readers fill the two material fields.
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include <gtest/gtest.h>

#include "embree_intersector.h"
#include "gltf_builder.h"
#include "integrator.h"
#include "naive_intersector.h"
#include "renderer.h"
#include "scene_builder.h"
#include "scene_loader.h"
#include "shadow_accumulator.h"
#include "temp_dir.h"

namespace {

using namespace rt;
using rt::test::SceneBuilder;

const Color kAttenuation(0.5f, 0.25f, 0.8f);
constexpr float kDistance = 2.0f;

// attenuationColor^(d / D) per channel, in double.
Color closedForm(double d, const Color& c = kAttenuation, double distance = kDistance) {
  Color out;
  for (int i = 0; i < 3; ++i) out[i] = float(std::pow(double(c[i]), d / distance));
  return out;
}

// Clear absorbing glass: k_t = 1 and ior 1, so rays pass straight on and only the volume tints.
Material absorbing(const Color& c = kAttenuation, float distance = kDistance,
                   const Color& kt = Color(1.0f)) {
  Material m;
  m.diffuse = Color(0.0f);
  m.transmit = kt;
  m.ior = 1.0f;
  m.attenuationColor = c;
  m.attenuationDistance = distance;
  return m;
}

void expectNear(const Color& got, const Color& want, float relative) {
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(got[i], want[i], relative * std::abs(want[i]) + 1e-30f)
        << "channel " << i << ": got " << got[i] << ", want " << want[i];
}

// A closed axis-aligned box as 12 triangles wound outward (counter-clockwise seen from outside).
TriangleMesh boxMesh(const glm::vec3& lo, const glm::vec3& hi) {
  TriangleMesh m;
  m.name = "box";
  const glm::vec3 c = 0.5f * (lo + hi), h = 0.5f * (hi - lo);
  for (int axis = 0; axis < 3; ++axis)
    for (const float s : {1.0f, -1.0f}) {
      const int a = axis, u = (axis + 1) % 3, v = (axis + 2) % 3;
      auto corner = [&](float su, float sv) {
        glm::vec3 p = c;
        p[a] += s * h[a];
        p[u] += su * h[u];
        p[v] += sv * h[v];
        return p;
      };
      const uint32_t first = uint32_t(m.positions.size());
      // e_u × e_v = e_a: this order faces +axis; reversed for the −axis face
      const std::array<glm::vec3, 4> quad = {corner(-1, -1), corner(1, -1), corner(1, 1),
                                             corner(-1, 1)};
      for (int k = 0; k < 4; ++k) m.positions.push_back(quad[s > 0 ? k : 3 - k]);
      m.triangles.push_back({first, first + 1, first + 2});
      m.triangles.push_back({first, first + 2, first + 3});
    }
  return m;
}

// One pixel looking down −z from z = 5 at a background of 1: what the object in front passes.
SceneBuilder onePixel() {
  SceneBuilder b(1, 1);
  b.camera().from = {0, 0, 5};
  b.camera().to = {0, 0, 0};
  b.render().background = Color(1.0f);
  return b;
}

// The pixel on both backends (naive in float and double), which must agree with each other.
Color pixelOnBothBackends(const Scene& s) {
  const EmbreeIntersector embree(s);
  const NaiveIntersector naive(s), naiveDouble(s, {.precision = Precision::Double});
  const Color e = render(s, embree).image.at(0, 0);
  expectNear(render(s, naive).image.at(0, 0), e, 1e-6f);
  expectNear(render(s, naiveDouble).image.at(0, 0), e, 1e-6f);
  return e;
}

// ------------------------------------------------------------------------- refracted rays

TEST(Absorption, ABoxSlabPassesTheClosedForm) {
  SceneBuilder b = onePixel();
  b.material("glass", absorbing());
  b.box({-1, -1, -0.5f}, {1, 1, 0.5f}, "glass");  // 1 thick along the view
  const Color got = pixelOnBothBackends(b.build());
  expectNear(got, closedForm(1.0), 1e-5f);
  expectNear(got, Color(std::sqrt(0.5f), 0.5f, std::sqrt(0.8f)), 1e-5f);  // c^(1/2)
}

TEST(Absorption, ASlabOfTwoPlanesPassesTheClosedForm) {
  SceneBuilder b = onePixel();
  b.material("glass", absorbing());
  // The medium lies between them: each plane's normal points out of it.
  b.plane({0, 0, 0.25f}, {0, 0, 1}, "glass");
  b.plane({0, 0, -0.5f}, {0, 0, -1}, "glass");
  expectNear(pixelOnBothBackends(b.build()), closedForm(0.75), 1e-5f);
}

TEST(Absorption, ASphereSeenAlongItsDiameter) {
  SceneBuilder b = onePixel();
  b.material("glass", absorbing());
  b.sphere({0, 0, 0}, 0.8f, "glass");
  expectNear(pixelOnBothBackends(b.build()), closedForm(1.6), 1e-5f);
}

TEST(Absorption, AClosedMeshAndAMirroredInstanceOfIt) {
  SceneBuilder b = onePixel();
  b.material("glass", absorbing());
  b.mesh(boxMesh({-1, -1, -0.75f}, {1, 1, 0.75f}), "glass");  // 1.5 thick
  expectNear(pixelOnBothBackends(b.build()), closedForm(1.5), 1e-5f);

  // Mirrored in x (the winding turns inward), shifted back in z: the normal follows the
  // transform, so the sides stay right.
  SceneBuilder m = onePixel();
  m.material("glass", absorbing());
  const uint32_t cube = m.instancedMesh(boxMesh({-1, -1, -0.5f}, {1, 1, 0.5f}), "glass");
  const glm::dmat4 mirror =
      glm::scale(glm::translate(glm::dmat4(1.0), glm::dvec3(0, 0, -1)), glm::dvec3(-1, 1, 1.5));
  m.instance(cube, AffineTransform(mirror));
  expectNear(pixelOnBothBackends(m.build()), closedForm(1.5), 1e-5f);
}

TEST(Absorption, ACameraInsideSeesTheWayOut) {
  // The camera ray starts inside: only the stretch to the exit is absorbed (the batch path of
  // camera rays, and the single-ray path --pixel takes).
  SceneBuilder b = onePixel();
  b.material("glass", absorbing());
  b.sphere({0, 0, 5}, 1.5f, "glass");
  const Scene s = b.build();
  expectNear(pixelOnBothBackends(s), closedForm(1.5), 1e-5f);
  const EmbreeIntersector embree(s);
  const WhittedIntegrator integrator(s, embree);
  Ray ray{s.camera.from, glm::vec3(0, 0, -1)};
  Hit hit;
  ASSERT_TRUE(embree.intersect(ray, hit));
  RayCounters counters;
  expectNear(integrator.shadeCameraRay(ray, hit, counters), closedForm(1.5), 1e-5f);
}

TEST(Absorption, FullAbsorptionInOneChannelAndNoneInAnother) {
  SceneBuilder b = onePixel();
  const Color c(0.0f, 1.0f, 0.5f);
  b.material("glass", absorbing(c, 0.5f));
  b.box({-1, -1, -0.5f}, {1, 1, 0.5f}, "glass");
  const Color got = pixelOnBothBackends(b.build());
  EXPECT_EQ(got.x, 0.0f);
  EXPECT_EQ(got.y, 1.0f);
  expectNear(got, Color(0.0f, 1.0f, 0.25f), 1e-5f);  // 0.5^(1 / 0.5)
}

TEST(Absorption, AWhiteAttenuationColourChangesNoBit) {
  SceneBuilder b = onePixel();
  b.material("clear", absorbing(Color(1.0f), kDistance));
  b.material("plain", absorbing(Color(1.0f), std::numeric_limits<float>::infinity()));
  b.sphere({0, 0, 0}, 0.8f, "clear");
  Scene s = b.build();
  const EmbreeIntersector a(s);
  const Color clear = render(s, a).image.at(0, 0);
  s.spheres[0].material = 2;
  const EmbreeIntersector c(s);
  EXPECT_EQ(render(s, c).image.at(0, 0), clear);
  EXPECT_EQ(clear, Color(1.0f));
}

// ----------------------------------------------------------------------------- shadow rays

// Four shapes 2 units tall along y, side by side along x (0, 3, 6, 9): a sphere, a capped
// cylinder, a box and a closed mesh box, all of one absorbing material.
Scene shapes(const Material& glass) {
  SceneBuilder b;
  b.material("glass", glass);
  b.sphere({0, 1, 0}, 1.0f, "glass");
  b.cylinder({3, 0, 0}, {3, 2, 0}, 1.0f, /*caps=*/true, "glass");
  b.box({5, 0, -1}, {7, 2, 1}, "glass");
  b.mesh(boxMesh({8, 0, -1}, {10, 2, 1}), "glass");
  return b.build();
}

// Straight up at x from y0 to y1, with a direction that is not unit length (as a point light's).
Ray up(float x, float y0, float y1) { return Ray{{x, y0, 0}, {0, 3, 0}, (y1 - y0) / 3.0f}; }

// The transmittance on every path: Embree single rays and a packet, naive in float and double.
Color transmittanceEverywhere(const Scene& s, const Ray& ray) {
  const EmbreeIntersector embree(s);
  const NaiveIntersector naive(s), naiveDouble(s, {.precision = Precision::Double});
  const Color e = embree.transmittance(ray);
  std::array<Ray, 3> rays = {ray, ray, ray};
  std::array<Color, 3> packet;
  embree.transmittanceCoherent(rays, packet);
  for (const Color& p : packet) expectNear(p, e, 1e-6f);
  expectNear(naive.transmittance(ray), e, 1e-6f);
  expectNear(naiveDouble.transmittance(ray), e, 1e-6f);
  return e;
}

TEST(AbsorptionShadows, ThroughEachShapeTheClosedForm) {
  const Scene s = shapes(absorbing());
  for (const float x : {0.0f, 3.0f, 6.0f, 9.0f}) {
    SCOPED_TRACE(x);
    expectNear(transmittanceEverywhere(s, up(x, -1, 5)), closedForm(2.0), 1e-6f);
    // From inside (a point on an inner surface): the stretch to the exit alone.
    expectNear(transmittanceEverywhere(s, up(x, 1.5f, 5)), closedForm(0.5), 1e-6f);
    // To a light inside: the stretch past the entry, toward no exit, is not absorbed.
    expectNear(transmittanceEverywhere(s, up(x, -1, 1)), Color(1.0f), 1e-6f);
  }
  // Along the row, through all four: 8 units inside in all.
  const Ray along{{-2, 1, 0}, {0.5f, 0, 0}, 26.0f};
  expectNear(transmittanceEverywhere(s, along), closedForm(8.0), 1e-5f);
}

TEST(AbsorptionShadows, SurfaceTransmittanceStillMultiplies) {
  const Color kt(0.5f, 0.25f, 1.0f);
  const Scene s = shapes(absorbing(kAttenuation, kDistance, kt));
  for (const float x : {0.0f, 3.0f, 6.0f, 9.0f}) {
    SCOPED_TRACE(x);
    expectNear(transmittanceEverywhere(s, up(x, -1, 5)), kt * kt * closedForm(2.0), 1e-6f);
  }
}

TEST(AbsorptionShadows, ATwoPlaneSlabAndTwoMedia) {
  SceneBuilder b;
  b.material("glass", absorbing());
  const Color other(0.9f, 0.5f, 0.1f);
  b.material("tinted", absorbing(other, 1.0f));
  b.plane({0, 2, 0}, {0, 1, 0}, "glass");  // the medium is 1 < y < 2
  b.plane({0, 1, 0}, {0, -1, 0}, "glass");
  b.sphere({0, 4, 0}, 0.5f, "tinted");
  const Scene s = b.build();
  expectNear(transmittanceEverywhere(s, up(0, 0, 3)), closedForm(1.0), 1e-6f);
  // Through the slab and the sphere (diameter 1).
  expectNear(transmittanceEverywhere(s, up(0, 0, 6)), closedForm(1.0) * closedForm(1.0, other, 1.0),
             1e-6f);
  // From inside the slab to a light inside the sphere: the slab's exit counts, nothing else.
  expectNear(transmittanceEverywhere(s, up(0, 1.25f, 4)), closedForm(0.75), 1e-6f);
}

TEST(AbsorptionShadows, FullAbsorptionBlocksOnlyItsChannel) {
  const Scene s = shapes(absorbing(Color(0.0f, 1.0f, 0.5f), 1.0f));
  const Color got = transmittanceEverywhere(s, up(6, -1, 5));
  EXPECT_EQ(got.x, 0.0f);
  EXPECT_EQ(got.y, 1.0f);
  expectNear(got, Color(0.0f, 1.0f, 0.25f), 1e-6f);
}

TEST(AbsorptionShadows, TheDirectTermOfALitFloorIsScaledByTheSlab) {
  // A floor at y = 0 under a light at y = 4, the slab 2 < y < 3 between them; the camera sees
  // the floor's point below the light from the side, under the slab.
  auto scene = [](bool slab) {
    SceneBuilder b(1, 1);
    b.material("glass", absorbing());
    b.plane({0, 0, 0}, {0, 1, 0});
    if (slab) b.box({-2, 2, -2}, {2, 3, 2}, "glass");
    b.light(PointLight{.position = {0, 4, 0}, .intensity = Color(10.0f)});
    b.camera().from = {0, 1, 5};
    b.camera().to = {0, 0, 0};
    return b.build();
  };
  const Color open = pixelOnBothBackends(scene(false));
  ASSERT_GT(open.x, 0.1f);
  expectNear(pixelOnBothBackends(scene(true)), open * closedForm(1.0), 1e-5f);
}

TEST(AbsorptionShadows, TheAccumulatorPairsEntriesWithExits) {
  const Absorption enter{Color(1.0f), 1}, leave{Color(1.0f), -1};
  ShadowAccumulator a;  // offered in any order, objects interleaved
  a.add(1, 0, 1, 4.0f, Color(1.0f), leave);
  a.add(0, 0, 0, 1.0f, Color(1.0f), enter);
  a.add(1, 0, 0, 3.0f, Color(1.0f), enter);
  a.add(0, 0, 1, 2.0f, Color(1.0f), leave);
  expectNear(a.product(), Color(float(std::exp(-2.0))), 1e-6f);
  ShadowAccumulator twice;  // the same exit offered twice counts once
  twice.add(0, 0, 0, 1.5f, Color(1.0f), leave);
  twice.add(0, 0, 0, 1.5f, Color(1.0f), leave);
  expectNear(twice.product(), Color(float(std::exp(-1.5))), 1e-6f);
  ShadowAccumulator huge;  // σ·t far past exp's range: 0, not NaN
  const float big = std::numeric_limits<float>::max();
  huge.add(0, 0, 0, 1.0f, Color(1.0f), {Color(big, 0.0f, 1.0f), 1});
  huge.add(0, 0, 1, 2.0f, Color(1.0f), {Color(big, 0.0f, 1.0f), -1});
  expectNear(huge.product(), Color(0.0f, 1.0f, float(std::exp(-1.0))), 1e-6f);
}

// --------------------------------------------------------------------------------- readers

using rt::test::Builder;
using rt::test::Json;

Json volumeMaterial(const Json& volume) {
  return Json::array({{{"pbrMetallicRoughness", {{"metallicFactor", 0.0}}},
                       {"extensions",
                        {{"KHR_materials_transmission", {{"transmissionFactor", 1.0}}},
                         {"KHR_materials_volume", volume}}}}});
}

Builder volumeFile(const Json& volume) {
  Builder b;
  b.doc["extensionsUsed"] = {"KHR_materials_transmission", "KHR_materials_volume"};
  b.doc["materials"] = volumeMaterial(volume);
  b.single(
      {{"attributes", {{"POSITION", b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0})}}}, {"material", 0}});
  return b;
}

TEST(AbsorptionReaders, GltfVolumeFillsTheMaterial) {
  Builder b = volumeFile({{"thicknessFactor", 0.5},
                          {"attenuationColor", {0.5, 0.25, 0.8}},
                          {"attenuationDistance", 2.0}});
  std::vector<std::string> warnings;
  const Scene s = rt::test::load(b, "volume", &warnings);
  for (const std::string& w : warnings) EXPECT_EQ(w.find("KHR_materials_volume"), w.npos) << w;
  ASSERT_EQ(s.materials.size(), 2u);
  const Material& m = s.materials[1];
  EXPECT_EQ(m.attenuationColor, kAttenuation);
  EXPECT_EQ(m.attenuationDistance, 2.0f);
  EXPECT_TRUE(m.absorbs());

  Builder defaults = volumeFile({{"thicknessFactor", 1.0}});
  const Material d = rt::test::load(defaults, "volume_defaults").materials[1];
  EXPECT_EQ(d.attenuationColor, Color(1.0f));
  EXPECT_EQ(d.attenuationDistance, std::numeric_limits<float>::infinity());
  EXPECT_FALSE(d.absorbs());
}

TEST(AbsorptionReaders, GltfVolumeErrorsNameThePath) {
  const std::string ep = "materials[0].extensions.KHR_materials_volume";
  for (const double bad : {0.0, -1.0}) {
    Builder b = volumeFile({{"attenuationDistance", bad}});
    const std::string e = rt::test::loadError(b, "volume_distance");
    EXPECT_NE(e.find(ep + ".attenuationDistance"), e.npos) << e;
    EXPECT_NE(e.find("must be > 0"), e.npos) << e;
  }
  Builder colour = volumeFile({{"attenuationColor", {0.5, 1.5, 0.5}}});
  const std::string e = rt::test::loadError(colour, "volume_colour");
  EXPECT_NE(e.find(ep + ".attenuationColor[1]"), e.npos) << e;
  Builder shape = volumeFile({{"attenuationColor", {0.5, 0.5}}});
  const std::string s = rt::test::loadError(shape, "volume_shape");
  EXPECT_NE(s.find(ep + ".attenuationColor"), s.npos) << s;
  EXPECT_NE(s.find("array of 3 numbers"), s.npos) << s;
}

TEST(AbsorptionReaders, JsonKeys) {
  const rt::test::TempDir dir;
  std::vector<std::string> warnings;
  const Scene s = loadScene(dir.write("scene.json", R"({"materials": {
      "glass": {"transmit": [1, 1, 1], "attenuation_color": [0.5, 0.25, 0.8],
                "attenuation_distance": 2},
      "clear": {"transmit": [1, 1, 1]}}})"),
                            warnings);
  ASSERT_EQ(s.materials.size(), 3u);
  EXPECT_EQ(s.materials[1].attenuationColor, kAttenuation);
  EXPECT_EQ(s.materials[1].attenuationDistance, 2.0f);
  EXPECT_EQ(s.materials[2].attenuationColor, Color(1.0f));
  EXPECT_EQ(s.materials[2].attenuationDistance, std::numeric_limits<float>::infinity());
}

}  // namespace
