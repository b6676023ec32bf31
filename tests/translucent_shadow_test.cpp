// Shadow rays through translucent spheres, cylinders, boxes and planes: each crossing multiplies
// k_t, in Embree (single rays and packets) as in the naive backend in double, and an opaque
// shape still blocks.
#include <array>

#include <gtest/gtest.h>

#include "embree_intersector.h"
#include "naive_intersector.h"
#include "renderer.h"
#include "scene_builder.h"

namespace {

using namespace rt;
using rt::test::SceneBuilder;

// k_t per channel of powers of two over four: squares and products of these are exact in float,
// so every expected transmittance below is exact.
const Color kGlass(0.5f, 0.25f, 0.75f);
const Color kTint(0.5f, 1.0f, 0.25f);

Material translucent(const Color& kt) {
  Material m;
  m.diffuse = Color(0.0f);
  m.transmit = kt;
  return m;
}

// One shape of each analytic kind side by side along x (at x = 0, 3, 6), centred on y = 1, and
// a translucent plane y = 3 above them; shadow rays go straight up from y = −1 to y = 5.
rt::Scene shapes(const Color& kt, bool planeToo) {
  SceneBuilder b;
  b.material("glass", translucent(kt));
  b.material("tint", translucent(kTint));
  b.sphere({0, 1, 0}, 1.0f, "glass");
  b.cylinder({3, 0, 0}, {3, 2, 0}, 1.0f, /*caps=*/true, "glass");
  b.box({5, 0, -1}, {7, 2, 1}, "glass");
  if (planeToo) b.plane({0, 3, 0}, {0, 1, 0}, "tint");
  return b.build();
}

Ray upThrough(float x) { return Ray{{x, -1, 0}, {0, 1, 0}, 6.0f}; }

TEST(TranslucentShadows, EachShapeIsCrossedTwice) {
  const rt::Scene s = shapes(kGlass, false);
  const EmbreeIntersector embree(s);
  const NaiveIntersector naive(s, {.precision = Precision::Double});
  const Color twice = kGlass * kGlass;  // in and out
  for (const float x : {0.0f, 3.0f, 6.0f}) {
    SCOPED_TRACE(x);
    EXPECT_EQ(embree.transmittance(upThrough(x)), twice);
    EXPECT_EQ(naive.transmittance(upThrough(x)), twice);
  }
  // Between the shapes the ray meets nothing.
  EXPECT_EQ(embree.transmittance(upThrough(1.5f)), Color(1.0f));
  // Along the row, through all three: six crossings.
  const Ray along{{-2, 1, 0}, {1, 0, 0}, 10.0f};
  const Color six = twice * twice * twice;
  EXPECT_EQ(embree.transmittance(along), six);
  EXPECT_EQ(naive.transmittance(along), six);
}

TEST(TranslucentShadows, APlaneIsCrossedOnceAndPacketsAgree) {
  const rt::Scene s = shapes(kGlass, true);
  const EmbreeIntersector embree(s);
  const NaiveIntersector naive(s, {.precision = Precision::Double});
  std::array<Ray, 16> rays;
  std::array<Color, 16> packet, single;
  for (size_t i = 0; i < rays.size(); ++i) rays[i] = upThrough(-1.5f + 0.6f * float(i));
  embree.transmittanceCoherent(rays, packet);
  int throughShape = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    SCOPED_TRACE(i);
    single[i] = naive.transmittance(rays[i]);
    EXPECT_EQ(packet[i], single[i]);
    EXPECT_EQ(embree.transmittance(rays[i]), single[i]);
    // Every ray crosses the plane once; some cross a shape too (twice).
    const bool shape = single[i] != kTint;
    if (shape) {
      EXPECT_EQ(single[i], kTint * kGlass * kGlass);
    }
    throughShape += shape;
  }
  EXPECT_GT(throughShape, 4);
  EXPECT_LT(throughShape, 16);
}

TEST(TranslucentShadows, AnOpaqueShapeAmongTranslucentOnesBlocks) {
  rt::Scene s = shapes(kGlass, false);
  s.cylinders[0].material = 0;  // the default material: opaque
  const EmbreeIntersector embree(s);
  const NaiveIntersector naive(s, {.precision = Precision::Double});
  EXPECT_EQ(embree.transmittance(upThrough(3.0f)), Color(0.0f));
  EXPECT_EQ(naive.transmittance(upThrough(3.0f)), Color(0.0f));
  EXPECT_EQ(embree.transmittance(upThrough(6.0f)), kGlass * kGlass);
}

// A rendered floor under the translucent shapes: Embree's shadow callbacks against the naive
// backend's loop over every shape. In float the naive backend runs the very routines Embree's
// user geometry runs, so the images are identical, bit for bit; with absorbing glass too (the
// shadow rays' Beer–Lambert factor; its closed forms are in absorption_test.cpp).
void expectRenderedShadowsMatch(const Material& glass) {
  SceneBuilder b(48, 16);
  b.material("glass", glass);
  b.sphere({0, 1, 0}, 1.0f, "glass");
  b.cylinder({3, 0, 0}, {3, 2, 0}, 1.0f, true, "glass");
  b.box({5, 0, -1}, {7, 2, 1}, "glass");
  b.plane({0, 0, 0}, {0, 1, 0});
  b.light(PointLight{.position = {3, 8, 0}, .intensity = Color(1.0f)});
  b.camera().from = {3, 4, 9};
  b.camera().to = {3, 0, 0};
  b.render().maxDepth = 0;
  const rt::Scene s = b.build();
  const EmbreeIntersector embree(s);
  const NaiveIntersector naive(s);
  const Framebuffer a = render(s, embree).image, c = render(s, naive).image;
  int shadowed = 0, differing = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    differing += a.pixels[i] != c.pixels[i];
    // k_t tints the floor's light
    shadowed += a.pixels[i].x > 0.0f && a.pixels[i].y < a.pixels[i].x;
  }
  EXPECT_EQ(differing, 0);
  EXPECT_GT(shadowed, 0);
}

TEST(TranslucentShadows, RenderedShadowsMatchTheNaiveBackend) {
  expectRenderedShadowsMatch(translucent(kGlass));
}

TEST(TranslucentShadows, RenderedAbsorbingShadowsMatchTheNaiveBackend) {
  Material glass = translucent(kGlass);
  glass.attenuationColor = Color(0.25f, 0.5f, 0.9f);
  glass.attenuationDistance = 1.5f;
  expectRenderedShadowsMatch(glass);
}

}  // namespace
