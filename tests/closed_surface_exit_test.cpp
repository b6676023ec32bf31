// Shadow rays that leave the inside of a closed sphere or capped cylinder nearly tangentially must
// still find their exit crossing: with the camera inside and the only light outside, the exact
// image is black. Both scenes lit 180 of 4,096 and 5,652 of 16,384 pixels while the stable
// quadratic lost the exit (its discriminant rounded away, or the far root rejected by the error
// bound meant for the near one).
#include <cstdint>
#include <string>

#include <gtest/gtest.h>

#include "embree_intersector.h"
#include "naive_intersector.h"
#include "renderer.h"
#include "scene_loader.h"

namespace {

rt::Scene load(const std::string& name) {
  std::vector<std::string> warnings;
  rt::Scene s = rt::loadScene(std::string(RT_SOURCE_DIR) + "/scenes/tests/" + name, warnings);
  EXPECT_TRUE(warnings.empty());
  return s;
}

struct Lit {
  uint64_t pixels = 0;  // with any channel above 0
  uint64_t shadowRays = 0;
};

Lit litPixels(const rt::Scene& scene, const rt::Intersector& intersector) {
  const rt::RenderResult r = rt::render(scene, intersector);
  Lit lit;
  for (const rt::Color& c : r.image.pixels)
    if (c.r > 0.0f || c.g > 0.0f || c.b > 0.0f) ++lit.pixels;
  lit.shadowRays = r.rays.shadow;
  return lit;
}

// Every backend and mode sees the inside dark. The shadow-ray count proves the light was tried
// from the pixels that face it (about half of them).
void expectDark(const std::string& name) {
  const rt::Scene s = load(name);
  const uint64_t pixels = uint64_t(s.image.width) * uint64_t(s.image.height);
  rt::EmbreeOptions single;
  single.packets = false;
  rt::NaiveOptions inDouble;
  inDouble.precision = rt::Precision::Double;
  const rt::EmbreeIntersector packets(s), alone(s, single);
  const rt::NaiveIntersector naive(s), naiveDouble(s, inDouble);
  const struct {
    const char* what;
    const rt::Intersector& intersector;
  } backends[] = {{"embree", packets},
                  {"embree, packets off", alone},
                  {"naive float", naive},
                  {"naive double", naiveDouble}};
  for (const auto& b : backends) {
    const Lit lit = litPixels(s, b.intersector);
    EXPECT_EQ(lit.pixels, 0u) << name << ", " << b.what;
    EXPECT_GT(lit.shadowRays, pixels / 4) << name << ", " << b.what;
  }
}

}  // namespace

TEST(ClosedSurfaceExit, SphereSeenFromInsideStaysDark) { expectDark("inside-sphere-shadow.json"); }

TEST(ClosedSurfaceExit, CappedCylinderSeenFromInsideStaysDark) {
  expectDark("inside-cylinder-shadow.json");
}
