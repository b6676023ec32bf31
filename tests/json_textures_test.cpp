// Image textures in JSON scenes: the shapes' texture coordinates in closed form, a textured plane
// rendered texel for texel, the "texture" key's errors.
#include <cmath>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <gtest/gtest.h>

#include "embree_intersector.h"
#include "image_encoders.h"
#include "input_error.h"
#include "ray_differential.h"
#include "renderer.h"
#include "scene_loader.h"
#include "shape_uv.h"
#include "surface_interaction.h"
#include "temp_dir.h"

using glm::dvec2;
using glm::dvec3;

namespace {

void expectUv(const dvec2& got, double u, double v) {
  EXPECT_NEAR(got.x, u, 1e-12) << "u";
  EXPECT_NEAR(got.y, v, 1e-12) << "v";
}

// u on a longitude's seam is 0 or 1, the same place.
void expectSeamUv(const dvec2& got, double v) {
  EXPECT_TRUE(std::abs(got.x) < 1e-12 || std::abs(got.x - 1.0) < 1e-12) << "u = " << got.x;
  EXPECT_NEAR(got.y, v, 1e-12) << "v";
}

// A 2 × 2 RGB PNG: red, green on the top row; blue, white below.
rt::test::Bytes twoByTwoPng() {
  rt::test::PngSpec spec;
  spec.width = 2;
  spec.height = 2;
  return rt::test::encodePng(spec, {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255});
}

std::string asText(const rt::test::Bytes& bytes) { return std::string(bytes.begin(), bytes.end()); }

// A scene of one plane y = 0 (normal +y, so u = x and v = z) under `material`, seen straight down
// by a 2 × 2 orthographic camera over x, z in [0, 2]: pixel (i, j) is centred on (i + ½, j + ½).
std::string planeScene(const std::string& material) {
  return R"({"image": {"width": 2, "height": 2},
    "camera": {"projection": "orthographic", "height": 2, "from": [1, 5, 1], "to": [1, 0, 1],
               "up": [0, 0, -1]},
    "render": {"ambient": [1, 1, 1], "max_depth": 1},
    "materials": {"wood": )" +
         material + R"(},
    "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "wood"}]})";
}

rt::Scene loadText(const rt::test::TempDir& dir, const std::string& text,
                   const rt::FileAccess& access = {}) {
  std::vector<std::string> warnings;
  rt::Scene scene = rt::loadSceneText(text, "<scene>", dir.path(), warnings, access);
  EXPECT_TRUE(warnings.empty()) << warnings.front();
  return scene;
}

std::string loadError(const rt::test::TempDir& dir, const std::string& text,
                      const rt::FileAccess& access = {}) {
  try {
    loadText(dir, text, access);
  } catch (const rt::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(ShapeUv, SphereLongitudeAndLatitude) {
  rt::Sphere s;
  s.center = glm::vec3(1, 2, 3);
  s.radius = 2;
  expectUv(rt::shapeUv(s, dvec3(1, 4, 3), 0), 0.5, 0.0);    // north pole: v = 0 (image row 0)
  expectUv(rt::shapeUv(s, dvec3(1, 0, 3), 0), 0.5, 1.0);    // south pole
  expectUv(rt::shapeUv(s, dvec3(1, 2, 5), 0), 0.5, 0.5);    // +z: the image's middle column
  expectUv(rt::shapeUv(s, dvec3(3, 2, 3), 0), 0.75, 0.5);   // +x
  expectUv(rt::shapeUv(s, dvec3(-1, 2, 3), 0), 0.25, 0.5);  // −x
  expectSeamUv(rt::shapeUv(s, dvec3(1, 2, 1), 0), 0.5);     // −z: the seam
  // 45° north of the equator, halfway from +z to +x
  const double h = 2.0 * std::sqrt(0.5), q = h * std::sqrt(0.5);
  expectUv(rt::shapeUv(s, dvec3(1 + q, 2 + h, 3 + q), 0), 0.625, 0.25);
}

TEST(ShapeUv, CylinderAngleAndHeight) {
  rt::Cylinder c;
  c.base = glm::vec3(0, 0, 0);
  c.top = glm::vec3(0, 2, 0);
  c.radius = 1;
  expectUv(rt::shapeUv(c, dvec3(0, 2, 1), rt::kCylinderSide), 0.5, 0.0);   // top rim at +z
  expectUv(rt::shapeUv(c, dvec3(1, 1, 0), rt::kCylinderSide), 0.75, 0.5);  // halfway up at +x
  expectUv(rt::shapeUv(c, dvec3(-1, 0.5, 0), rt::kCylinderSide), 0.25, 0.75);
  expectSeamUv(rt::shapeUv(c, dvec3(0, 0, -1), rt::kCylinderSide), 1.0);  // base rim at −z
  // the caps: x and z over [−r, r] to [0, 1]
  expectUv(rt::shapeUv(c, dvec3(0, 2, 0), rt::kCylinderTopCap), 0.5, 0.5);
  expectUv(rt::shapeUv(c, dvec3(1, 2, 0), rt::kCylinderTopCap), 1.0, 0.5);
  expectUv(rt::shapeUv(c, dvec3(0, 0, -1), rt::kCylinderBaseCap), 0.5, 0.0);
}

TEST(ShapeUv, TiltedCylinderFollowsItsAxis) {
  // Along +x: axisFrame(+x) gives a = (0, 0, −1) and b = (0, 1, 0); v runs from top to base.
  rt::Cylinder c;
  c.base = glm::vec3(0, 0, 0);
  c.top = glm::vec3(4, 0, 0);
  c.radius = 1;
  dvec3 a, b;
  rt::axisFrame(dvec3(1, 0, 0), a, b);
  EXPECT_NEAR(glm::length(glm::cross(a, dvec3(1, 0, 0)) - b), 0.0, 1e-15);
  expectUv(rt::shapeUv(c, dvec3(1, 0, 0) + b, rt::kCylinderSide), 0.5, 0.75);
  expectUv(rt::shapeUv(c, dvec3(3, 0, 0) + a, rt::kCylinderSide), 0.75, 0.25);
}

TEST(ShapeUv, BoxFacesCornerToCorner) {
  rt::Box b;
  b.min = glm::vec3(-1, 0, 2);
  b.max = glm::vec3(3, 1, 4);
  // Each face's corner at uv (0, 0) (the top left seen from outside) and (1, 1).
  struct Face {
    uint8_t face;
    dvec3 topLeft, bottomRight;
  };
  const Face faces[] = {{0, {-1, 1, 2}, {-1, 0, 4}},  // −x
                        {1, {3, 1, 4}, {3, 0, 2}},    // +x
                        {2, {-1, 0, 4}, {3, 0, 2}},   // −y
                        {3, {-1, 1, 2}, {3, 1, 4}},   // +y
                        {4, {3, 1, 2}, {-1, 0, 2}},   // −z
                        {5, {-1, 1, 4}, {3, 0, 4}}};  // +z
  for (const Face& f : faces) {
    SCOPED_TRACE("face " + std::to_string(f.face));
    expectUv(rt::shapeUv(b, f.topLeft, f.face), 0.0, 0.0);
    expectUv(rt::shapeUv(b, f.bottomRight, f.face), 1.0, 1.0);
    expectUv(rt::shapeUv(b, 0.5 * (f.topLeft + f.bottomRight), f.face), 0.5, 0.5);
  }
}

TEST(ShapeUv, LongitudeChangeWrapsAtTheSeam) {
  const rt::Sphere s;
  const glm::vec2 across = rt::uvChange(s, 0, dvec2(0.99, 0.5), dvec2(0.01, 0.5));
  EXPECT_NEAR(across.x, 0.02f, 1e-6f);
  const glm::vec2 back = rt::uvChange(s, 0, dvec2(0.01, 0.5), dvec2(0.99, 0.5));
  EXPECT_NEAR(back.x, -0.02f, 1e-6f);
  const rt::Box box;  // no seam: the change is the difference
  EXPECT_NEAR(rt::uvChange(box, 1, dvec2(0.99, 0), dvec2(0.01, 0)).x, -0.98f, 1e-6f);
}

TEST(JsonTextures, SphereFootprintAcrossTheSeamIsSmall) {
  // A hit at the seam (−z) with a footprint of 0.01 sideways: du is 0.01 / (2π), not ~1.
  const rt::test::TempDir dir("rt_json_textures");
  dir.write("t.png", asText(twoByTwoPng()));
  const rt::Scene scene = loadText(dir, R"({"materials": {"m": {"texture": {"file": "t.png"}}},
      "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}]})");
  const rt::Ray ray{glm::vec3(0, 0, -5), glm::vec3(0, 0, 1)};
  const rt::EmbreeIntersector intersector(scene);
  rt::Hit hit;
  ASSERT_TRUE(intersector.intersect(ray, hit));
  const rt::SurfaceInteraction si = rt::surfaceInteraction(scene, ray, hit);
  EXPECT_TRUE(std::abs(si.uv[0].x) < 1e-6f || std::abs(si.uv[0].x - 1.0f) < 1e-6f) << si.uv[0].x;
  EXPECT_NEAR(si.uv[0].y, 0.5f, 1e-6f);
  rt::RayDifferential rd{glm::vec3(0.01f, 0, 0), glm::vec3(0, 0.01f, 0), glm::vec3(0.0f),
                         glm::vec3(0.0f)};
  const rt::SurfaceDifferentials f =
      rt::surfaceDifferentials(scene, hit, si, ray.origin, ray.direction, rd);
  EXPECT_NEAR(std::abs(f.duvdx[0].x), 0.01f / (2.0f * 3.14159265f), 1e-5f);
  EXPECT_NEAR(f.duvdx[0].y, 0.0f, 1e-5f);
  EXPECT_NEAR(std::abs(f.duvdy[0].y), 0.01f / 3.14159265f, 1e-5f);
}

TEST(JsonTextures, PlaneShowsEachTexelInPlace) {
  const rt::test::TempDir dir("rt_json_textures");
  dir.write("t.png", asText(twoByTwoPng()));
  const rt::Scene scene = loadText(dir, planeScene(R"({"diffuse": [1, 1, 1],
                          "texture": {"file": "t.png", "scale": 2, "filter": "nearest"}})"));
  ASSERT_EQ(scene.images.size(), 1u);
  const rt::EmbreeIntersector intersector(scene);
  const rt::RenderResult result = rt::render(scene, intersector);
  // Ambient light only: each pixel is k_a = k_d = its texel.
  const rt::Color want[2][2] = {{{1, 0, 0}, {0, 1, 0}}, {{0, 0, 1}, {1, 1, 1}}};
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x) {
      SCOPED_TRACE("pixel " + std::to_string(x) + ", " + std::to_string(y));
      const rt::Color got = result.image.at(x, y);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[y][x][c], 1e-6f) << "channel " << c;
    }
}

TEST(JsonTextures, TrianglesTakeTheirUvs) {
  // The plane's view of a quad over x, z in [0, 2] with uvs at its corners: the same texels.
  const rt::test::TempDir dir("rt_json_textures");
  dir.write("t.png", asText(twoByTwoPng()));
  std::string text = planeScene(R"({"diffuse": [1, 1, 1],
                                    "texture": {"file": "t.png", "filter": "nearest"}})");
  const std::string plane =
      R"({"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "wood"})";
  text.replace(text.find(plane), plane.size(),
               R"({"type": "triangles", "material": "wood",
                   "vertices": [[0, 0, 0], [2, 0, 0], [2, 0, 2], [0, 0, 2]],
                   "indices": [[0, 2, 1], [0, 3, 2]],
                   "uvs": [[0, 0], [1, 0], [1, 1], [0, 1]]})");
  const rt::Scene scene = loadText(dir, text);
  const rt::EmbreeIntersector intersector(scene);
  const rt::RenderResult result = rt::render(scene, intersector);
  const rt::Color want[2][2] = {{{1, 0, 0}, {0, 1, 0}}, {{0, 0, 1}, {1, 1, 1}}};
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x)
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(result.image.at(x, y)[c], want[y][x][c], 1e-6f) << x << ", " << y;
  // One [u, v] per vertex, or an error naming the key.
  text.replace(text.find("[[0, 0], [1, 0]"), 8, "[[0, 0, 0],");
  const std::string e = loadError(dir, text);
  EXPECT_NE(e.find("/objects/0/uvs/0"), std::string::npos) << e;
}

TEST(JsonTextures, OneImagePerFileName) {
  const rt::test::TempDir dir("rt_json_textures");
  dir.write("t.png", asText(twoByTwoPng()));
  const rt::Scene scene = loadText(dir, R"({"materials": {
      "a": {"texture": {"file": "t.png"}}, "b": {"texture": {"file": "t.png", "scale": 3}}}})");
  ASSERT_EQ(scene.images.size(), 1u);
  EXPECT_EQ(scene.materials[1].diffuseTexture.image, 0);
  EXPECT_EQ(scene.materials[2].diffuseTexture.image, 0);
  EXPECT_FLOAT_EQ(scene.materials[2].diffuseTexture.uvTransform[0][0], 1.0f / 3.0f);
  EXPECT_EQ(scene.materials[2].diffuseTexture.magFilter, rt::TexelFilter::Linear);
}

TEST(JsonTextures, ErrorsNameTheKeyAndTheFile) {
  const rt::test::TempDir dir("rt_json_textures");
  dir.write("t.png", asText(twoByTwoPng()));
  dir.write("bad.png", "not an image");
  const auto error = [&](const std::string& texture, const rt::FileAccess& access = {}) {
    return loadError(dir, planeScene(R"({"texture": )" + texture + "}"), access);
  };
  std::string e = error(R"({"file": "missing.png"})");
  EXPECT_NE(e.find("/materials/wood/texture/file"), std::string::npos) << e;
  EXPECT_NE(e.find("missing.png"), std::string::npos) << e;
  e = error(R"({"file": "bad.png"})");
  EXPECT_NE(e.find("/materials/wood/texture/file"), std::string::npos) << e;
  EXPECT_NE(e.find("bad.png"), std::string::npos) << e;
  e = error(R"({"file": 3})");
  EXPECT_NE(e.find("/materials/wood/texture/file"), std::string::npos) << e;
  e = error(R"({"file": "t.png", "scale": "big"})");
  EXPECT_NE(e.find("/materials/wood/texture/scale"), std::string::npos) << e;
  e = error(R"({"file": "t.png", "scale": 0})");
  EXPECT_NE(e.find("/materials/wood/texture/scale"), std::string::npos) << e;
  e = error(R"({"file": "t.png", "filter": "cubic"})");
  EXPECT_NE(e.find("/materials/wood/texture/filter"), std::string::npos) << e;
  e = error(R"({"file": "t.png", "sclae": 2})");
  EXPECT_NE(e.find("sclae"), std::string::npos) << e;
  e = error(R"({"scale": 2})");
  EXPECT_NE(e.find("/materials/wood/texture"), std::string::npos) << e;
  EXPECT_NE(e.find("file"), std::string::npos) << e;
  e = error(R"("t.png")");
  EXPECT_NE(e.find("/materials/wood/texture"), std::string::npos) << e;
  e = error(R"({"file": "../t.png"})");
  EXPECT_NE(e.find("outside"), std::string::npos) << e;
  // Over the texel budget: 4 texels against 3.
  rt::FileAccess tight;
  tight.maxTexels = 3;
  e = error(R"({"file": "t.png"})", tight);
  EXPECT_NE(e.find("/materials/wood/texture/file"), std::string::npos) << e;
  EXPECT_NE(e.find("t.png"), std::string::npos) << e;
  EXPECT_NE(e.find("budget"), std::string::npos) << e;
}
