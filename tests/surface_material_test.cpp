// The checker's cell parity, against integer arithmetic and the limits of double.
#include <cmath>
#include <cstdint>
#include <limits>

#include <gtest/gtest.h>

#include "scene_builder.h"
#include "surface_material.h"

namespace {

rt::Scene checkerScene(float size) {
  rt::test::SceneBuilder b;
  rt::Material m;
  m.diffuse = rt::Color(1.0f, 0.0f, 0.0f);
  m.checker = rt::Checker{rt::Color(0.0f, 0.0f, 1.0f), size};
  b.material("default", m);  // material 0, which a default SurfaceInteraction names
  return b.build();
}

// True where the checker shows its second colour.
bool second(const rt::Scene& scene, const glm::vec3& pattern, bool planar) {
  rt::SurfaceInteraction si;
  si.pattern = pattern;
  return rt::evaluateMaterial(scene, si, planar).kd.z == 1.0f;
}

bool oddCell(float coordinate, float size) {
  return (int64_t(std::floor(double(coordinate) / double(size))) % 2) != 0;
}

}  // namespace

TEST(Checker, CellParityMatchesIntegerArithmetic) {
  for (const float size : {1.0f, 0.5f, 0.37f}) {
    const rt::Scene scene = checkerScene(size);
    int wrong = 0, seconds = 0, cases = 0;
    for (int i = -400; i <= 400; ++i)
      for (int j = -7; j <= 7; ++j) {
        const glm::vec3 p(0.0731f * float(i), 1.13f * float(j) + 0.01f, -0.618f * float(i + j));
        const bool planar = (i + j) % 2 == 0;
        const bool expected =
            (oddCell(p.x, size) != oddCell(p.y, size)) != (!planar && oddCell(p.z, size));
        wrong += second(scene, p, planar) != expected;
        seconds += expected;
        ++cases;
      }
    EXPECT_EQ(wrong, 0) << "size " << size;
    EXPECT_GT(seconds, 0);  // both colours occur
    EXPECT_LT(seconds, cases);
  }
}

// Past 2^53 every double is an even integer; an infinite or NaN cell counts as even.
TEST(Checker, HugeAndNonFiniteCoordinatesAreEvenCells) {
  const rt::Scene scene = checkerScene(1.0f);
  const float inf = std::numeric_limits<float>::infinity(),
              nan = std::numeric_limits<float>::quiet_NaN();
  for (const float c : {3e38f, -3e38f, 1.2e16f, inf, -inf, nan}) {
    EXPECT_FALSE(second(scene, glm::vec3(c, 0.5f, 0.5f), true)) << c;
    // the other coordinate's odd cell decides
    EXPECT_TRUE(second(scene, glm::vec3(c, 1.5f, 0.5f), true)) << c;
  }
  // The largest odd cell float coordinates reach, 2^24 − 1, and its even neighbour.
  EXPECT_TRUE(second(scene, glm::vec3(16777215.0f, 0.5f, 0.5f), true));
  EXPECT_FALSE(second(scene, glm::vec3(16777214.0f, 0.5f, 0.5f), true));
}
