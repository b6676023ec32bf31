// glTF files built here and rendered: each image is checked against values predicted by hand
// (closed forms for texels, interpolation, cones, projections and placements).
#include <gtest/gtest.h>

#include <png.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "embree_intersector.h"
#include "exposure.h"
#include "gltf_builder.h"
#include "naive_intersector.h"
#include "renderer.h"
#include "scene_loader.h"

using namespace rt;
using namespace rt::test;

namespace {

// An 8-bit PNG (channels 1–4) encoded in memory, rows from the top.
std::string encodePng(int width, int height, int channels, const std::vector<uint8_t>& samples) {
  std::string out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    ADD_FAILURE() << "libpng failed to encode the test image";
    return {};
  }
  png_set_write_fn(
      png, &out,
      [](png_structp p, png_bytep data, png_size_t n) {
        static_cast<std::string*>(png_get_io_ptr(p))
            ->append(reinterpret_cast<const char*>(data), n);
      },
      nullptr);
  const int types[] = {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_COLOR_TYPE_RGB,
                       PNG_COLOR_TYPE_RGBA};
  png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), 8, types[channels - 1],
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y)
    png_write_row(
        png, const_cast<png_bytep>(samples.data() + size_t(y) * size_t(width) * size_t(channels)));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

// The sRGB decoding written out independently of the renderer's.
double srgb(int c) {
  const double v = c / 255.0;
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

// A quad in the z = 0 plane over [x0, x1] × [y0, y1], facing +z, with texture coordinates
// (0, 0) at the top-left corner and (1, 1) at the bottom-right.
int quadPrimitive(Builder& b, Json& primitive, float x0, float y0, float x1, float y1,
                  bool withUv = true) {
  const int pos = b.positions({x0, y1, 0, x1, y1, 0, x0, y0, 0, x1, y0, 0});
  const int ind = b.accessor(b.view(std::vector<uint16_t>{0, 2, 1, 1, 2, 3}), kUShort, "SCALAR", 6);
  primitive = {{"attributes", {{"POSITION", pos}}}, {"indices", ind}};
  if (withUv)
    primitive["attributes"]["TEXCOORD_0"] =
        b.accessor(b.view(std::vector<float>{0, 0, 1, 0, 0, 1, 1, 1}), kFloat, "VEC2", 4);
  return pos;
}

// An orthographic camera on +z looking down −z, spanning ±xmag × ±ymag.
void orthoCamera(Builder& b, double xmag, double ymag, double z = 5.0) {
  b.doc["cameras"] = Json::array(
      {{{"type", "orthographic"},
        {"orthographic", {{"xmag", xmag}, {"ymag", ymag}, {"znear", 0.1}, {"zfar", 100.0}}}}});
  b.doc["nodes"].push_back({{"translation", {0, 0, z}}, {"camera", 0}});
  b.doc["scenes"][0]["nodes"].push_back(int(b.doc["nodes"].size()) - 1);
}

Json unlitMaterial(Json pbr = Json::object()) {
  return {{"pbrMetallicRoughness", pbr}, {"extensions", {{"KHR_materials_unlit", Json::object()}}}};
}

void useUnlit(Builder& b) { b.doc["extensionsUsed"].push_back("KHR_materials_unlit"); }

void addPngImage(Builder& b, const std::string& png, int wrapS = 33071, int wrapT = 33071) {
  b.doc["images"] = Json::array({{{"uri", "data:image/png;base64," + base64(png)}}});
  b.doc["samplers"] = Json::array({{{"wrapS", wrapS}, {"wrapT", wrapT}}});
  b.doc["textures"] = Json::array({{{"source", 0}, {"sampler", 0}}});
}

Framebuffer renderAt(Scene scene, int width, int height, const Intersector* with = nullptr) {
  scene.image.width = width;
  scene.image.height = height;
  if (with) return render(scene, *with).image;
  const EmbreeIntersector embree(scene);
  return render(scene, embree).image;
}

// The pixel whose centre is nearest world (x, y) under an orthographic view of ±xmag × ±ymag.
std::pair<int, int> pixelAt(double x, double y, double xmag, double ymag, int width, int height) {
  return {int(std::floor((x / xmag + 1.0) * 0.5 * width)),
          int(std::floor((1.0 - y / ymag) * 0.5 * height))};
}

// A 2 × 2 lossless WebP of sRGB (200, 100, 50) everywhere, as Pillow 9.4 encodes it
// (Image.new("RGB", (2, 2), (200, 100, 50)).save(f, "WEBP", lossless=True)).
const unsigned char kWebp2x2[] = {0x52, 0x49, 0x46, 0x46, 0x1e, 0x00, 0x00, 0x00, 0x57, 0x45,
                                  0x42, 0x50, 0x56, 0x50, 0x38, 0x4c, 0x11, 0x00, 0x00, 0x00,
                                  0x2f, 0x01, 0x40, 0x00, 0x00, 0x07, 0x50, 0xb2, 0x22, 0x57,
                                  0xa6, 0xff, 0x81, 0x88, 0xe8, 0x7f, 0x00, 0x00};

// The texture of addPngImage shown through EXT_texture_webp by kWebp2x2, in a buffer view
// (tinygltf reads data URIs of PNG, JPEG, BMP and GIF only); the PNG stays the fallback.
void addWebpImage(Builder& b) {
  b.doc["extensionsUsed"].push_back("EXT_texture_webp");
  const int view = b.view(std::vector<unsigned char>(std::begin(kWebp2x2), std::end(kWebp2x2)));
  b.doc["images"].push_back({{"bufferView", view}, {"mimeType", "image/webp"}});
  b.doc["textures"][0]["extensions"] = {
      {"EXT_texture_webp", {{"source", int(b.doc["images"].size()) - 1}}}};
}

bool mapsMention(const std::string& needle) {
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line))
    if (line.find(needle) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST(GltfRender, VertexColouredTriangleCentreIsTheMeanOfItsVertexColours) {
  Builder b;
  useUnlit(b);
  // Pixel (32, 32) of a 64×64 view of ±1 has its centre at (1/64, −1/64): the triangle's centroid.
  const float cx = 1.0f / 64, cy = -1.0f / 64;
  const int pos = b.positions({cx - 0.6f, cy - 0.3f, 0, cx + 0.6f, cy - 0.3f, 0, cx, cy + 0.6f, 0});
  const std::vector<float> colors = {1.0f, 0.0f, 0.0f, 0.0f, 0.5f, 0.0f, 0.25f, 0.25f, 0.75f};
  const int col = b.accessor(b.view(colors), kFloat, "VEC3", 3);
  b.doc["materials"] = Json::array({unlitMaterial()});
  b.single({{"attributes", {{"POSITION", pos}, {"COLOR_0", col}}}, {"material", 0}});
  orthoCamera(b, 1, 1);
  const Scene s = load(b, "vertex_colours");
  const Framebuffer image = renderAt(s, 64, 64);
  const Color mean((1.0f + 0.0f + 0.25f) / 3, (0.0f + 0.5f + 0.25f) / 3, (0.0f + 0.0f + 0.75f) / 3);
  // Float barycentrics at the centroid are within a few 1e-7 of 1/3 each.
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(image.at(32, 32)[k], mean[k], 1e-5) << k;
  // Off the centroid the colour is a different blend: the test would see a constant colour.
  EXPECT_GT(std::abs(image.at(32, 40).x - mean.x) + std::abs(image.at(32, 40).y - mean.y), 1e-3);
}

TEST(GltfRender, Srgb128TexelDecodesTo0_2158) {
  Builder b;
  useUnlit(b);
  addPngImage(b, encodePng(1, 1, 3, {128, 128, 128}));
  b.doc["materials"] = Json::array({unlitMaterial({{"baseColorTexture", {{"index", 0}}}})});
  Json prim;
  quadPrimitive(b, prim, -1, -1, 1, 1);
  prim["material"] = 0;
  b.single(prim);
  orthoCamera(b, 0.5, 0.5);
  const Scene s = load(b, "srgb128");
  ASSERT_EQ(s.images.size(), 1u);
  const Framebuffer image = renderAt(s, 4, 4);
  EXPECT_NEAR(image.at(1, 2).x, 0.2158, 1e-4);  // 0.21586…, the figure to four places
  EXPECT_NEAR(image.at(1, 2).x, srgb(128), 1e-6);
}

TEST(GltfRender, TexelsAndBilinearBlendsLandAtPredictedPixels) {
  // Two texels in a row: sRGB 64 and 255. A 2-pixel-wide view of the quad puts pixel centres on
  // the texel centres (u = 1/4, 3/4); a 4-pixel view puts them at u = 1/8 … 7/8, a quarter of a
  // texel off each centre, where the wrap mode decides the outer pixels' neighbours.
  const double t0 = srgb(64), t1 = srgb(255);
  struct Case {
    int wrap;
    double edge0, edge3;         // pixels 0 and 3 of the 4-wide view
  } cases[] = {{33071, t0, t1},  // clamp: the edge texel alone
                                 // repeat: the far texel wraps in
               {10497, 0.75 * t0 + 0.25 * t1, 0.75 * t1 + 0.25 * t0},
               {33648, t0, t1}};  // mirrored: the texel itself again
  for (const Case& c : cases) {
    SCOPED_TRACE(c.wrap);
    Builder b;
    useUnlit(b);
    addPngImage(b, encodePng(2, 1, 3, {64, 64, 64, 255, 255, 255}), c.wrap, c.wrap);
    b.doc["materials"] = Json::array({unlitMaterial({{"baseColorTexture", {{"index", 0}}}})});
    Json prim;
    quadPrimitive(b, prim, -1, -1, 1, 1);
    prim["material"] = 0;
    b.single(prim);
    orthoCamera(b, 1, 1);
    const Scene s = load(b, "texels");
    const Framebuffer two = renderAt(s, 2, 2);
    EXPECT_NEAR(two.at(0, 0).x, t0, 1e-5);
    EXPECT_NEAR(two.at(1, 1).x, t1, 1e-5);
    const Framebuffer four = renderAt(s, 4, 4);
    EXPECT_NEAR(four.at(0, 1).x, c.edge0, 1e-5);
    EXPECT_NEAR(four.at(1, 1).x, 0.75 * t0 + 0.25 * t1, 1e-5);
    EXPECT_NEAR(four.at(2, 1).x, 0.25 * t0 + 0.75 * t1, 1e-5);
    EXPECT_NEAR(four.at(3, 1).x, c.edge3, 1e-5);
  }
}

TEST(GltfRender, TextureTransformOffsetsTheLookup) {
  // KHR_texture_transform with offset (0.5, 0): u' = u + 0.5, so with repeat the two texels swap.
  const double t0 = srgb(64), t1 = srgb(255);
  Builder b;
  useUnlit(b);
  b.doc["extensionsUsed"].push_back("KHR_texture_transform");
  addPngImage(b, encodePng(2, 1, 3, {64, 64, 64, 255, 255, 255}), 10497, 10497);
  b.doc["materials"] = Json::array({unlitMaterial(
      {{"baseColorTexture",
        {{"index", 0}, {"extensions", {{"KHR_texture_transform", {{"offset", {0.5, 0.0}}}}}}}}})});
  Json prim;
  quadPrimitive(b, prim, -1, -1, 1, 1);
  prim["material"] = 0;
  b.single(prim);
  orthoCamera(b, 1, 1);
  const Framebuffer two = renderAt(load(b, "texture_transform"), 2, 2);
  EXPECT_NEAR(two.at(0, 0).x, t1, 1e-5);
  EXPECT_NEAR(two.at(1, 0).x, t0, 1e-5);
}

TEST(GltfRender, MaskCutsOutWhereAlphaIsBelowTheCutoff) {
  // Alpha 0 and 255 in two texels, clamped: bilinear α = clamp(2u − 1/2, 0, 1) reaches the
  // cutoff 0.5 at u = 1/2 exactly, so the left half of the quad is cut away.
  Builder b;
  useUnlit(b);
  addPngImage(b, encodePng(2, 1, 4, {255, 255, 255, 0, 255, 255, 255, 255}));
  Json material = unlitMaterial({{"baseColorTexture", {{"index", 0}}}});
  material["alphaMode"] = "MASK";
  b.doc["materials"] = Json::array({material});
  Json prim;
  quadPrimitive(b, prim, -1, -1, 1, 1);
  prim["material"] = 0;
  b.single(prim);
  orthoCamera(b, 1, 0.25);  // rendered 16 × 4
  const Scene s = load(b, "mask");
  const NaiveIntersector naive(s);
  for (const Intersector* backend :
       {static_cast<const Intersector*>(nullptr), static_cast<const Intersector*>(&naive)}) {
    const Framebuffer image = renderAt(s, 16, 4, backend);
    for (int x = 0; x < 16; ++x) EXPECT_EQ(image.at(x, 2).x, x < 8 ? 0.0f : 1.0f) << x;
  }
}

TEST(GltfRender, SmoothNormalsShadeByTheInterpolatedNormal) {
  // Vertex normals tilted ±α about y at x = ∓1; a directional light and the view both along −z.
  // The material (base 1, metallic 0, roughness 1) gives k_d = 1, k_s = 0.04, n = 1, so a pixel
  // shows k_d·N·L + k_s·max(0, R·V) = n_z + 0.04·(2n_z² − 1), n the normalised blend.
  const double alpha = 0.5;
  Builder b;
  b.doc["extensionsUsed"] = {"KHR_lights_punctual"};
  b.doc["extensions"] = {
      {"KHR_lights_punctual",
       {{"lights", Json::array({{{"type", "directional"}, {"intensity", std::numbers::pi}}})}}}};
  b.doc["materials"] = Json::array(
      {{{"pbrMetallicRoughness", {{"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}}}});
  Json prim;
  quadPrimitive(b, prim, -1, -1, 1, 1, false);
  const float s = float(std::sin(alpha)), c = float(std::cos(alpha));
  prim["attributes"]["NORMAL"] = b.accessor(
      b.view(std::vector<float>{-s, 0, c, s, 0, c, -s, 0, c, s, 0, c}), kFloat, "VEC3", 4);
  prim["material"] = 0;
  b.single(prim);
  b.doc["nodes"].push_back({{"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  b.doc["scenes"][0]["nodes"].push_back(1);
  orthoCamera(b, 1, 0.25);  // rendered 16 × 4
  const Framebuffer image = renderAt(load(b, "smooth"), 16, 4);
  for (int x = 0; x < 16; ++x) {
    const double u = (x + 0.5) / 16;  // 0 at x = −1, 1 at x = +1
    const double nx = (2 * u - 1) * std::sin(alpha), nz = std::cos(alpha);
    const double z = nz / std::hypot(nx, nz);
    EXPECT_NEAR(image.at(x, 1).x, z + 0.04 * std::max(0.0, 2 * z * z - 1), 2e-5) << x;
  }
}

namespace {

// A 20 × 20 floor at y = 0 seen from above by an orthographic camera (±4), lit by one
// KHR_lights_punctual light `height` above the origin shining down; `light` is that light's JSON.
Framebuffer floorUnder(Json light, int size, double height = 2.0) {
  Builder b;
  b.doc["extensionsUsed"] = {"KHR_lights_punctual"};
  b.doc["extensions"] = {{"KHR_lights_punctual", {{"lights", Json::array({light})}}}};
  b.doc["materials"] = Json::array({{{"pbrMetallicRoughness", {{"metallicFactor", 0.0}}}}});
  const int pos = b.positions({-10, 0, -10, 10, 0, -10, -10, 0, 10, 10, 0, 10});
  const int ind = b.accessor(b.view(std::vector<uint16_t>{0, 2, 1, 1, 2, 3}), kUShort, "SCALAR", 6);
  b.single({{"attributes", {{"POSITION", pos}}}, {"indices", ind}, {"material", 0}});
  const Json down = {-std::sqrt(0.5), 0.0, 0.0, std::sqrt(0.5)};  // −90° about x: −z turns to −y
  b.doc["nodes"].push_back({{"translation", {0.0, height, 0.0}},
                            {"rotation", down},
                            {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  b.doc["cameras"] = Json::array(
      {{{"type", "orthographic"},
        {"orthographic", {{"xmag", 4.0}, {"ymag", 4.0}, {"znear", 0.1}, {"zfar", 100.0}}}}});
  b.doc["nodes"].push_back({{"translation", {0, 5, 0}}, {"rotation", down}, {"camera", 0}});
  b.doc["scenes"][0]["nodes"] = {0, 1, 2};
  return renderAt(load(b, "floor"), size, size);
}

// The floor point under pixel (x, y) of `size`: its distance ρ from the point below the light.
double rho(int x, int y, int size) {
  const double wx = ((x + 0.5) / size * 2 - 1) * 4, wz = ((y + 0.5) / size * 2 - 1) * 4;
  return std::hypot(wx, wz);
}

}  // namespace

TEST(GltfRender, SpotConeFollowsTheSpecsFalloff) {
  // Against the same light without a cone, the image differs by the cone's factor alone:
  // clamp((cos θ − cos outer) / (cos inner − cos outer), 0, 1)², cos θ = 2 / √(4 + ρ²).
  const double inner = 0.3, outer = 0.6;
  const int n = 48;
  const Framebuffer spot =
      floorUnder({{"type", "spot"},
                  {"intensity", 10.0},
                  {"spot", {{"innerConeAngle", inner}, {"outerConeAngle", outer}}}},
                 n);
  const Framebuffer point = floorUnder({{"type", "point"}, {"intensity", 10.0}}, n);
  int inside = 0, outside = 0, ramp = 0;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const double r = rho(x, y, n);
      const double cosTheta = 2.0 / std::sqrt(4.0 + r * r);
      const double t =
          std::clamp((cosTheta - std::cos(outer)) / (std::cos(inner) - std::cos(outer)), 0.0, 1.0);
      ASSERT_GT(point.at(x, y).x, 0.0f);
      EXPECT_NEAR(spot.at(x, y).x / point.at(x, y).x, t * t, 1e-4) << x << "," << y;
      inside += t == 1.0;
      outside += t == 0.0;
      ramp += t > 0.0 && t < 1.0;
    }
  // The view holds all three regions: the inner cone (ρ < 0.62), the ramp and beyond (ρ > 1.37).
  EXPECT_GT(inside, 20);
  EXPECT_GT(ramp, 50);
  EXPECT_GT(outside, 500);
}

TEST(GltfRender, RangeAppliesTheSpecsWindow) {
  // range 3: × clamp(1 − (d/3)⁴, 0, 1), d = √(4 + ρ²); the light reaches ρ = √5 and no farther.
  const int n = 32;
  const Framebuffer ranged =
      floorUnder({{"type", "point"}, {"intensity", 10.0}, {"range", 3.0}}, n);
  const Framebuffer open = floorUnder({{"type", "point"}, {"intensity", 10.0}}, n);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const double r = rho(x, y, n), d2 = 4.0 + r * r;
      const double window = std::clamp(1.0 - d2 * d2 / 81.0, 0.0, 1.0);
      EXPECT_NEAR(ranged.at(x, y).x / open.at(x, y).x, window, 1e-4) << x << "," << y;
    }
}

TEST(GltfRender, InverseSquareIsNotClampedNearTheLight) {
  // 0.5 above the floor; pixel (8, 8) of 16 sees the floor point (0.25, 0.25): d² = 0.375 < 1,
  // so a clamped min(1, 1/d²) would show 1 where glTF's inverse square shows 1/d² = 2.67.
  const Framebuffer near = floorUnder({{"type", "point"}, {"intensity", 1.0}}, 16, 0.5);
  const double r = rho(8, 8, 16), d2 = 0.25 + r * r, cosTheta = 0.5 / std::sqrt(d2);
  ASSERT_LT(d2, 1.0);
  // I/π · (k_d·cos θ + k_s·(R·V)^n) / d² with k_d = 1, k_s = 0.04, n = 1 and R·V = cos θ (the
  // view is the normal), so 1.04·cos θ / (π d²).
  const double expected = 1.04 * cosTheta / (std::numbers::pi * d2);
  // Float shading: a few roundings of values near 1, relative 1e-6; the clamp would be 2.67× off.
  EXPECT_NEAR(near.at(8, 8).x, expected, 1e-5 * expected);
  EXPECT_GT(near.at(8, 8).x, 2.0 * 1.04 * cosTheta / std::numbers::pi);  // beyond any clamped value
}

TEST(GltfRender, PerspectiveYfovFramesThePredictedRows) {
  // yfov = 2·atan(1/2) from 2 away: a quad of half-height 1/2 fills half the view's height.
  Builder b;
  useUnlit(b);
  b.doc["materials"] = Json::array({unlitMaterial()});
  Json prim;
  quadPrimitive(b, prim, -0.5f, -0.5f, 0.5f, 0.5f, false);
  prim["material"] = 0;
  b.single(prim);
  b.doc["cameras"] = Json::array(
      {{{"type", "perspective"},
        {"perspective", {{"yfov", 2 * std::atan(0.5)}, {"znear", 0.1}, {"aspectRatio", 2.0}}}}});
  b.doc["nodes"].push_back({{"translation", {0, 0, 2}}, {"camera", 0}});
  b.doc["scenes"][0]["nodes"].push_back(1);
  const Scene s = load(b, "yfov");
  EXPECT_EQ(s.image.height, 320);  // 640 / aspectRatio
  const Framebuffer image = renderAt(s, 64, 64);
  int rows = 0, columns = 0;
  for (int i = 0; i < 64; ++i) {
    rows += image.at(32, i).x > 0.5f;
    columns += image.at(i, 32).x > 0.5f;
  }
  EXPECT_EQ(rows, 32);
  EXPECT_EQ(columns, 32);
}

TEST(GltfRender, OrthographicExtentIsTheSameAtAnyDistance) {
  for (double z : {5.0, 50.0}) {
    SCOPED_TRACE(z);
    Builder b;
    useUnlit(b);
    b.doc["materials"] = Json::array({unlitMaterial()});
    Json prim;
    quadPrimitive(b, prim, -1, -0.5f, 1, 0.5f, false);
    prim["material"] = 0;
    b.single(prim);
    orthoCamera(b, 2, 1, z);
    const Scene s = load(b, "ortho");
    EXPECT_EQ(s.camera.projection, Projection::Orthographic);
    EXPECT_EQ(s.image.height, 320);  // 640 · ymag / xmag
    const Framebuffer image = renderAt(s, 128, 64);
    int rows = 0, columns = 0;
    for (int i = 0; i < 128; ++i) columns += image.at(i, 32).x > 0.5f;
    for (int i = 0; i < 64; ++i) rows += image.at(64, i).x > 0.5f;
    EXPECT_EQ(columns, 64);  // x in (−1, 1) of ±2
    EXPECT_EQ(rows, 32);     // y in (−0.5, 0.5) of ±1
  }
}

TEST(GltfRender, ExposureScalesTheImageByPowersOfTwo) {
  Builder b;
  b.doc["materials"] = Json::array(
      {{{"pbrMetallicRoughness", {{"metallicFactor", 0.0}}}, {"emissiveFactor", {0.1, 0.2, 0.3}}}});
  Json prim;
  quadPrimitive(b, prim, -1, -1, 1, 1, false);
  prim["material"] = 0;
  b.single(prim);
  orthoCamera(b, 2, 2);
  Scene s = load(b, "exposure");  // lit by the default headlight
  const Framebuffer plain = renderAt(s, 16, 16);
  applyExposure(s, 1.0f);
  const Framebuffer brighter = renderAt(s, 16, 16);
  int lit = 0;
  for (size_t i = 0; i < plain.pixels.size(); ++i) {
    EXPECT_EQ(brighter.pixels[i], 2.0f * plain.pixels[i]) << i;  // exact: a power of two
    lit += plain.pixels[i].x > 0.0f;
  }
  EXPECT_GT(lit, 0);
}

namespace {

// A ±0.1 quad mesh placed by `nodes` (each a node JSON, mesh 0 added), seen by an orthographic
// ±1 camera; every node is a root unless it appears as another's child.
Scene quadsPlacedBy(std::vector<Json> nodes, const std::vector<int>& roots) {
  Builder b;
  useUnlit(b);
  b.doc["materials"] = Json::array({unlitMaterial()});
  Json prim;
  quadPrimitive(b, prim, -0.1f, -0.1f, 0.1f, 0.1f, false);
  prim["material"] = 0;
  b.single(prim);
  b.doc["nodes"] = Json::array();
  for (Json& n : nodes) b.doc["nodes"].push_back(n);
  b.doc["scenes"][0]["nodes"] = roots;
  orthoCamera(b, 1, 1);
  return load(b, "instances");
}

}  // namespace

TEST(GltfRender, SharedMeshIsInstancedAndLandsAtPredictedPixels) {
  // Three placements of one mesh: two translated, one under a translated parent with scale 2.
  const Scene s = quadsPlacedBy({{{"mesh", 0}, {"translation", {-0.5, 0, 0}}},
                                 {{"mesh", 0}, {"translation", {0.5, 0, 0}}},
                                 {{"translation", {0, 0.5, 0}}, {"children", {3}}},
                                 {{"mesh", 0}, {"scale", {2, 2, 2}}}},
                                {0, 1, 2});
  EXPECT_EQ(s.instances.size(), 3u);
  EXPECT_EQ(s.storedTriangleCount(), 2u);
  EXPECT_EQ(s.triangleCount(), 6u);
  const NaiveIntersector naive(s);
  for (const Intersector* backend :
       {static_cast<const Intersector*>(nullptr), static_cast<const Intersector*>(&naive)}) {
    const Framebuffer image = renderAt(s, 64, 64, backend);
    auto lit = [&](double x, double y) {
      const auto [px, py] = pixelAt(x, y, 1, 1, 64, 64);
      return image.at(px, py).x > 0.5f;
    };
    EXPECT_TRUE(lit(-0.5, 0));
    EXPECT_TRUE(lit(0.5, 0));
    EXPECT_FALSE(lit(-0.5 + 0.15, 0));  // beyond the ±0.1 quad
    EXPECT_TRUE(lit(0.15, 0.5));        // inside the scaled ±0.2 quad
    EXPECT_FALSE(lit(0.25, 0.5));
    EXPECT_FALSE(lit(0, 0));
  }
}

TEST(GltfRender, InstancesHaveTheirOwnObjectIds) {
  const Scene s = quadsPlacedBy(
      {{{"mesh", 0}, {"translation", {-0.5, 0, 0}}}, {{"mesh", 0}, {"translation", {0.5, 0, 0}}}},
      {0, 1});
  ASSERT_EQ(s.instances.size(), 2u);
  EXPECT_NE(s.instances[0].objectId, s.instances[1].objectId);
}

TEST(GltfRender, HundredTwentyFiveCopiesStoreTheMeshOnce) {
  std::vector<Json> nodes;
  std::vector<int> roots;
  for (int i = 0; i < 125; ++i) {
    nodes.push_back(
        {{"mesh", 0},
         {"translation", {(i % 5) * 0.4 - 0.8, (i / 5 % 5) * 0.4 - 0.8, -(i / 25) * 1.0}}});
    roots.push_back(i);
  }
  const Scene many = quadsPlacedBy(nodes, roots);
  const Scene one = quadsPlacedBy({nodes[0]}, {0});
  EXPECT_EQ(many.instances.size(), 125u);
  EXPECT_EQ(many.storedTriangleCount(), one.storedTriangleCount());
  EXPECT_EQ(many.triangleCount(), 125u * 2u);
  EXPECT_TRUE(one.instances.empty());  // placed once: baked
}

TEST(GltfRender, GpuInstancingPlacesEveryInstance) {
  Builder b;
  useUnlit(b);
  b.doc["extensionsUsed"].push_back("EXT_mesh_gpu_instancing");
  b.doc["materials"] = Json::array({unlitMaterial()});
  Json prim;
  quadPrimitive(b, prim, -0.1f, -0.1f, 0.1f, 0.1f, false);
  prim["material"] = 0;
  const int t =
      b.accessor(b.view(std::vector<float>{-0.5f, 0, 0, 0, 0, 0, 0.5f, 0, 0}), kFloat, "VEC3", 3);
  const int sc =
      b.accessor(b.view(std::vector<float>{1, 1, 1, 1, 1, 1, 2, 2, 2}), kFloat, "VEC3", 3);
  Json node = {{"translation", {0, 0.5, 0}}};
  node["extensions"]["EXT_mesh_gpu_instancing"]["attributes"] = {{"TRANSLATION", t}, {"SCALE", sc}};
  b.single(prim, node);
  orthoCamera(b, 1, 1);
  const Scene s = load(b, "gpu_instancing");
  ASSERT_EQ(s.instances.size(), 3u);
  const Framebuffer image = renderAt(s, 64, 64);
  auto lit = [&](double x, double y) {
    const auto [px, py] = pixelAt(x, y, 1, 1, 64, 64);
    return image.at(px, py).x > 0.5f;
  };
  EXPECT_TRUE(lit(-0.5, 0.5));
  EXPECT_TRUE(lit(0, 0.5));
  EXPECT_TRUE(lit(0.65, 0.5));   // the third, scaled ×2 about its own origin
  EXPECT_FALSE(lit(0.15, 0.5));  // between the second and third
  EXPECT_FALSE(lit(0, 0));       // the node's translation applies
}

TEST(GltfRender, OnlyWebpTexturesLoadOpenImageIo) {
  // In a fresh process (the threadsafe style re-runs this binary for the one test; a plain fork
  // of a process holding TBB's and the decoder's threads can deadlock): whatever ran before in
  // this one may already have loaded the decoder.
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        Builder plain;
        Json prim;
        quadPrimitive(plain, prim, -1, -1, 1, 1);
        plain.single(prim);
        load(plain, "untextured");
        if (mapsMention("libOpenImageIO")) std::exit(1);  // an untextured scene loaded the decoder
        Builder textured;
        addPngImage(textured, encodePng(1, 1, 3, {10, 20, 30}));
        textured.doc["materials"] =
            Json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
        Json prim2;
        quadPrimitive(textured, prim2, -1, -1, 1, 1);
        prim2["material"] = 0;
        textured.single(prim2);
        // glTF's images are PNG or JPEG, which the input stage decodes itself.
        const Scene s = load(textured, "textured");
        if (s.images.size() != 1 || mapsMention("libOpenImageIO")) std::exit(2);
        // EXT_texture_webp's WebP is decoded by the module.
        addWebpImage(textured);
        const Scene w = load(textured, "webp_textured");
        std::exit(w.images.size() == 1 && mapsMention("libOpenImageIO") ? 0 : 3);
      },
      ::testing::ExitedWithCode(0), "");
}

TEST(GltfRender, TextureTransformRotatesAsTheSampleExpects) {
  // KHR_texture_transform's TextureTransformTest shows its green marker only when a rotation θ
  // takes uv (1, 0) to (cos θ, −sin θ) and (0, 1) to (sin θ, cos θ), with offset applied last.
  Builder b;
  b.doc["extensionsUsed"] = {"KHR_texture_transform"};
  addPngImage(b, encodePng(1, 1, 3, {255, 255, 255}));
  const double theta = 0.392699;
  b.doc["materials"] = Json::array(
      {{{"pbrMetallicRoughness",
         {{"baseColorTexture",
           {{"index", 0},
            {"extensions",
             {{"KHR_texture_transform",
               {{"rotation", theta}, {"offset", {0.25, 0.5}}, {"scale", {2.0, 3.0}}}}}}}}}}}});
  Json prim;
  quadPrimitive(b, prim, -1, -1, 1, 1);
  prim["material"] = 0;
  b.single(prim);
  const Scene s = load(b, "rotation");
  const TextureRef& ref = s.materials[1].diffuseTexture;
  ASSERT_TRUE(ref.valid());
  const glm::vec3 u = ref.uvTransform * glm::vec3(1, 0, 1),
                  v = ref.uvTransform * glm::vec3(0, 1, 1);
  EXPECT_NEAR(u.x, 0.25 + 2 * std::cos(theta), 1e-6);
  EXPECT_NEAR(u.y, 0.5 - 2 * std::sin(theta), 1e-6);
  EXPECT_NEAR(v.x, 0.25 + 3 * std::sin(theta), 1e-6);
  EXPECT_NEAR(v.y, 0.5 + 3 * std::cos(theta), 1e-6);
}

TEST(GltfRender, JsonObjectPlacesAnInstancedGltfUnderItsTransform) {
  // Two placements of one mesh in the glTF; the JSON object translates the whole file by
  // (0, 0.5, 0): each instance's transform composes it, the mesh stays stored once.
  Builder b;
  Json prim;
  quadPrimitive(b, prim, -0.1f, -0.1f, 0.1f, 0.1f, false);
  b.single(prim, {{"translation", {-0.5, 0, 0}}});
  b.doc["nodes"].push_back({{"mesh", 0}, {"translation", {0.5, 0, 0}}});
  b.doc["scenes"][0]["nodes"] = {0, 1};
  const std::filesystem::path gltf = b.write("json_instances");
  const std::filesystem::path json = std::filesystem::path(gltf).replace_extension(".json");
  std::ofstream(json) << R"({"objects": [{"type": "mesh", "file": ")" << gltf.filename().string()
                      << R"(", "transform": [{"translate": [0, 0.5, 0]}]}]})";
  std::vector<std::string> warnings;
  const Scene s = loadScene(json, warnings);
  std::filesystem::remove(gltf);
  std::filesystem::remove(json);
  ASSERT_EQ(s.instances.size(), 2u);
  EXPECT_EQ(s.storedTriangleCount(), 2u);
  const glm::dvec3 p0 = s.instanceTransform(0).pointToWorld(glm::dvec3(0.0));
  const glm::dvec3 p1 = s.instanceTransform(1).pointToWorld(glm::dvec3(0.0));
  EXPECT_EQ(p0, glm::dvec3(-0.5, 0.5, 0));
  EXPECT_EQ(p1, glm::dvec3(0.5, 0.5, 0));
  EXPECT_EQ(s.instances[0].objectId, s.instances[1].objectId);  // one JSON object, one id
}

// EXT_texture_webp: the extension's image is the one shown, its `source` (a PNG of another colour
// here) only the fallback for readers without WebP.
TEST(GltfRender, WebpTextureThroughExtTextureWebp) {
  Builder b;
  useUnlit(b);
  addPngImage(b, encodePng(1, 1, 3, {0, 255, 0}));
  addWebpImage(b);
  b.doc["materials"] = Json::array({unlitMaterial({{"baseColorTexture", {{"index", 0}}}})});
  Json prim;
  quadPrimitive(b, prim, -1, -1, 1, 1);
  prim["material"] = 0;
  b.single(prim);
  orthoCamera(b, 0.5, 0.5);
  const Scene s = load(b, "webp");
  ASSERT_EQ(s.images.size(), 1u);  // the fallback PNG is not decoded
  const Framebuffer image = renderAt(s, 4, 4);
  EXPECT_NEAR(image.at(1, 2).x, srgb(200), 1e-6);
  EXPECT_NEAR(image.at(1, 2).y, srgb(100), 1e-6);
  EXPECT_NEAR(image.at(1, 2).z, srgb(50), 1e-6);

  // An extension source that names no image is an error at its own path.
  b.doc["textures"][0]["extensions"]["EXT_texture_webp"]["source"] = 7;
  try {
    load(b, "webp_missing");
    ADD_FAILURE() << "a missing EXT_texture_webp image loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("textures[0].extensions.EXT_texture_webp.source: image 7 "
                                         "does not exist"),
              std::string::npos)
        << e.what();
  }
}
