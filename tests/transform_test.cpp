// Transforms: the order of steps, analytic shapes hit in object space, baked meshes and planes,
// a moved object landing at the predicted pixel, moved boxes and composed instance rotations.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

#include "analytic_shapes.h"
#include "bounds3d.h"
#include "embree_intersector.h"
#include "input_error.h"
#include "instance_placement.h"
#include "renderer.h"
#include "scene_loader.h"
#include "surface_interaction.h"

using glm::dvec3;
using glm::vec3;
namespace fs = std::filesystem;

namespace {

rt::Scene loadText(const std::string& json) {
  const fs::path file =
      fs::temp_directory_path() / ("rt_transform_" + std::to_string(::getpid()) + ".json");
  std::ofstream(file) << json;
  std::vector<std::string> warnings;
  try {
    rt::Scene s = rt::loadScene(file, warnings);
    fs::remove(file);
    return s;
  } catch (...) {
    fs::remove(file);
    throw;
  }
}

std::string sphereWith(const std::string& transform) {
  return R"({"objects": [{"type": "sphere", "transform": )" + transform + "}]}";
}

dvec3 mapped(const rt::Scene& s, dvec3 p) {
  return s.transforms.at(s.spheres.at(0).transform).pointToWorld(p);
}

void expectNear(const dvec3& a, const dvec3& b, double tolerance = 1e-12) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], tolerance) << "component " << i;
}

}  // namespace

TEST(Transform, StepsApplyInOrder) {
  expectNear(
      mapped(loadText(sphereWith(R"([{"scale": 2}, {"translate": [1, 0, 0]}])")), dvec3(1, 0, 0)),
      dvec3(3, 0, 0));
  expectNear(
      mapped(loadText(sphereWith(R"([{"translate": [1, 0, 0]}, {"scale": 2}])")), dvec3(1, 0, 0)),
      dvec3(4, 0, 0));
  // A right-handed quarter turn about z takes x to y.
  expectNear(mapped(loadText(sphereWith(R"([{"rotate": [[0, 0, 2], 90]}])")), dvec3(1, 0, 0)),
             dvec3(0, 1, 0));
  // Row-major matrix: the translation is the last column as written.
  expectNear(
      mapped(loadText(sphereWith(
                 R"([{"matrix": [[1, 0, 0, 5], [0, 2, 0, 6], [0, 0, 3, 7], [0, 0, 0, 1]]}])")),
             dvec3(1, 1, 1)),
      dvec3(6, 8, 10));
  // Per-axis scale.
  expectNear(mapped(loadText(sphereWith(R"([{"scale": [1, -2, 3]}])")), dvec3(1, 1, 1)),
             dvec3(1, -2, 3));
}

TEST(Transform, NoTransformStoresNothing) {
  const rt::Scene s =
      loadText(R"({"objects": [{"type": "sphere"}, {"type": "box", "transform": []}]})");
  EXPECT_EQ(s.spheres[0].transform, rt::kNoTransform);
  EXPECT_EQ(s.boxes[0].transform, rt::kNoTransform);
  EXPECT_TRUE(s.transforms.empty());
}

TEST(Transform, BadStepsNameTheirPlace) {
  const auto message = [](const std::string& transform) {
    try {
      loadText(sphereWith(transform));
    } catch (const rt::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(R"([{"scale": 0}])").find("/objects/0/transform/0/scale"), std::string::npos);
  EXPECT_NE(message(R"([{"rotate": [[0, 0, 0], 30]}])").find("/objects/0/transform/0/rotate/0"),
            std::string::npos);
  EXPECT_NE(message(R"([{"translate": [1, 2, 3], "scale": 2}])").find("exactly one"),
            std::string::npos);
  EXPECT_NE(message(R"([{"shear": 1}])").find("/objects/0/transform/0"), std::string::npos);
  EXPECT_NE(message(R"([{"matrix": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]]}])")
                .find("affine"),
            std::string::npos);
  EXPECT_NE(message(R"([{"matrix": [[1, 0, 0, 0], [2, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}])")
                .find("singular"),
            std::string::npos);
  EXPECT_NE(message(R"({"scale": 2})").find("/objects/0/transform"),
            std::string::npos);  // not a list
}

TEST(Transform, ScaledSphereIsAnEllipsoid) {
  const rt::Scene s = loadText(sphereWith(R"([{"scale": [2, 1, 1]}])"));
  const rt::Sphere& e = s.spheres[0];
  auto hits = rt::intersectAnalytic(e, s, vec3(0, 0, 5), vec3(0, 0, -1), 0.0f, 1e30f);
  ASSERT_EQ(hits.count, 2);
  EXPECT_FLOAT_EQ(hits.t[0], 4.0f);
  hits = rt::intersectAnalytic(e, s, vec3(5, 0, 0), vec3(-1, 0, 0), 0.0f, 1e30f);
  ASSERT_EQ(hits.count, 2);
  EXPECT_FLOAT_EQ(hits.t[0], 3.0f);  // the long axis reaches x = 2
  EXPECT_FLOAT_EQ(hits.t[1], 7.0f);
  // At (√2, √½, 0) on x²/4 + y² = 1 the normal is ∝ (x/4, y, 0), by the inverse transpose.
  const vec3 target(float(std::sqrt(2.0)), float(std::sqrt(0.5)), 0.0f);
  const rt::Ray ray{target + vec3(0, 0, 3), vec3(0, 0, -1)};
  rt::Hit hit{.t = 3.0f, .kind = rt::ShapeKind::Sphere};
  const rt::SurfaceInteraction si = rt::surfaceInteraction(s, ray, hit);
  const vec3 expected = glm::normalize(vec3(target.x / 4.0f, target.y, 0.0f));
  EXPECT_NEAR(si.ng.x, expected.x, 1e-6f);
  EXPECT_NEAR(si.ng.y, expected.y, 1e-6f);
  EXPECT_NEAR(si.ng.z, expected.z, 1e-6f);
  // The surface point lies on the ellipsoid.
  EXPECT_NEAR(si.p.x * si.p.x / 4.0f + si.p.y * si.p.y + si.p.z * si.p.z, 1.0f, 1e-6f);
}

TEST(Transform, RotatedCylinderAndBoxAreHitInObjectSpace) {
  // A unit cylinder along +y, turned a quarter about z: its axis runs along −x from the origin.
  const rt::Scene s = loadText(R"({"objects": [
      {"type": "cylinder", "base": [0, 0, 0], "top": [0, 1, 0], "transform": [{"rotate": [[0, 0, 1], 90]}]},
      {"type": "box", "min": [0, 0, 0], "max": [1, 2, 3], "transform": [{"rotate": [[0, 0, 1], 90]}, {"translate": [10, 0, 0]}]}]})");
  auto hits =
      rt::intersectAnalytic(s.cylinders[0], s, vec3(-0.5f, 0, 5), vec3(0, 0, -1), 0.0f, 1e30f);
  ASSERT_EQ(hits.count, 2);
  EXPECT_NEAR(hits.t[0], 4.0f, 1e-6f);
  EXPECT_EQ(hits.part[0], rt::kCylinderSide);
  // Along the axis from beyond the top cap (at x = −1): the caps at t = 1 and 2.
  hits = rt::intersectAnalytic(s.cylinders[0], s, vec3(-2, 0.25f, 0), vec3(1, 0, 0), 0.0f, 1e30f);
  ASSERT_EQ(hits.count, 2);
  EXPECT_NEAR(hits.t[0], 1.0f, 1e-6f);
  EXPECT_NEAR(hits.t[1], 2.0f, 1e-6f);
  EXPECT_EQ(hits.part[0], rt::kCylinderTopCap);
  EXPECT_EQ(hits.part[1], rt::kCylinderBaseCap);
  // The box [0,1]×[0,2]×[0,3] turned: x ∈ [−2, 0], y ∈ [0, 1], then moved to x ∈ [8, 10].
  hits = rt::intersectAnalytic(s.boxes[0], s, vec3(0, 0.5f, 1), vec3(1, 0, 0), 0.0f, 1e30f);
  ASSERT_EQ(hits.count, 2);
  EXPECT_NEAR(hits.t[0], 8.0f, 1e-5f);
  EXPECT_NEAR(hits.t[1], 10.0f, 1e-5f);
  const rt::Ray ray{vec3(0, 0.5f, 1), vec3(1, 0, 0)};
  const rt::SurfaceInteraction si = rt::surfaceInteraction(
      s, ray, rt::Hit{.t = hits.t[0], .kind = rt::ShapeKind::Box, .prim = hits.part[0]});
  EXPECT_NEAR(si.ng.x, -1.0f, 1e-6f);  // the face met first faces −x in the world
  EXPECT_NEAR(si.p.x, 8.0f, 1e-5f);
}

TEST(Transform, MirroredMeshKeepsItsOutwardWinding) {
  // A counter-clockwise triangle facing +z, mirrored in x: baked vertices with the winding
  // flipped still face +z (the mirror image of +z in the x = 0 plane).
  const rt::Scene s = loadText(R"({"objects": [{"type": "triangles",
      "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "indices": [[0, 1, 2]], "transform": [{"scale": [-1, 1, 1]}]}]})");
  const auto& m = s.meshes[0];
  const glm::uvec3 t = m.triangles[0];
  const vec3 n =
      glm::cross(m.positions[t.y] - m.positions[t.x], m.positions[t.z] - m.positions[t.x]);
  EXPECT_GT(n.z, 0.0f);
  EXPECT_EQ(m.positions[1], vec3(-1, 0, 0));
}

TEST(Transform, PlanesAreBaked) {
  const rt::Scene s = loadText(R"({"objects": [{"type": "plane", "point": [0, 1, 0],
      "transform": [{"rotate": [[0, 0, 1], 90]}, {"translate": [0, 0, 3]}]}]})");
  EXPECT_NEAR(s.planes[0].normal.x, -1.0f, 1e-6f);
  EXPECT_NEAR(s.planes[0].normal.y, 0.0f, 1e-6f);
  EXPECT_NEAR(s.planes[0].point.x, -1.0f, 1e-6f);
  EXPECT_NEAR(s.planes[0].point.z, 3.0f, 1e-6f);
}

TEST(Transform, AMovedObjectLandsAtThePredictedPixel) {
  // An emissive sphere of radius 0.05 moved to (1, 0.5, 0), seen from (0, 0, 5) with a 45° field
  // on 200×200: its centre projects to x = (1 + 0.2/tan 22.5°)·100, y = (1 − 0.1/tan 22.5°)·100.
  rt::Scene s = loadText(R"({"image": {"width": 200, "height": 200},
      "materials": {"glow": {"diffuse": [0, 0, 0], "emission": [1, 1, 1]}},
      "objects": [{"type": "sphere", "radius": 0.05, "material": "glow", "transform": [{"translate": [1, 0.5, 0]}]}]})");
  const rt::EmbreeIntersector intersector(s);
  const rt::Framebuffer image = rt::render(s, intersector).image;
  double sx = 0, sy = 0, n = 0;
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 200; ++x)
      if (image.at(x, y).x > 0.5f) sx += x + 0.5, sy += y + 0.5, n += 1;
  ASSERT_GT(n, 4);
  const double t = std::tan(22.5 * M_PI / 180.0);
  EXPECT_NEAR(sx / n, (1.0 + 0.2 / t) * 100.0, 0.5);
  EXPECT_NEAR(sy / n, (1.0 - 0.1 / t) * 100.0, 0.5);
}

// Bounds3d::transformed takes per row the least (greatest) products and sums them in glm's order;
// it must equal the box of the 8 corners moved one by one through glm's matrix-vector product,
// for rotations, mirrors, shears, zero and negative scales, and boxes that straddle the origin.
TEST(Transform, MovedBoxEqualsTheBoxOfItsMovedCorners) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> pick(0, 4);
  auto entry = [&] {
    switch (pick(rng)) {  // exact zeros and ones, as translations and axis swaps give
      case 0: return 0.0;
      case 1: return 1.0;
      case 2: return -1.0;
      case 3: return std::ldexp(unit(rng), int(unit(rng) * 40));
      default: return unit(rng) * 3.0;
    }
  };
  for (int trial = 0; trial < 20000; ++trial) {
    glm::dmat4 m(1.0);
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 3; ++r) m[c][r] = entry();
    rt::Bounds3d box;
    box.extend(dvec3(unit(rng), unit(rng), unit(rng)) * std::ldexp(1.0, int(unit(rng) * 20)));
    box.extend(dvec3(unit(rng), unit(rng), unit(rng)) * std::ldexp(1.0, int(unit(rng) * 20)));
    rt::Bounds3d corners;
    for (int i = 0; i < 8; ++i) corners.extend(dvec3(m * glm::dvec4(box.corner(i), 1.0)));
    const rt::Bounds3d moved = box.transformed(m);
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(moved.lo[k], corners.lo[k]) << "trial " << trial << " axis " << k;
      ASSERT_EQ(moved.hi[k], corners.hi[k]) << "trial " << trial << " axis " << k;
    }
  }
  glm::dmat4 full(2.0);  // no zero entry: the 8 corners of an empty box would move to ±inf
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 3; ++r) full[c][r] = 0.5 + c + 0.25 * r;
  EXPECT_TRUE(rt::Bounds3d{}.transformed(full).empty());
}

// The identity quaternion skips the arithmetic; the matrix must have the bits the arithmetic
// gives, and a quaternion with a negative zero (whose product has a −0 entry) must not skip it.
TEST(Transform, IdentityRotationHasTheComposedBits) {
  auto general = [](double x, double y, double z, double w) {
    const glm::dquat q(w, x, y, z);
    return glm::dmat4(glm::mat3_cast(q / glm::length(q)));
  };
  auto sameBits = [](const glm::dmat4& a, const glm::dmat4& b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
  };
  EXPECT_TRUE(sameBits(*rt::rotationMatrix(0, 0, 0, 1), general(0, 0, 0, 1)));
  EXPECT_TRUE(sameBits(*rt::rotationMatrix(-0.0, 0, 0, 1), general(-0.0, 0, 0, 1)));
  EXPECT_FALSE(sameBits(general(-0.0, 0, 0, 1), glm::dmat4(1.0)));  // the case is real
  rt::InstanceTRS trs;
  trs.translation = vec3(1.5f, -0.0f, 3e7f);
  glm::dmat4 composed = general(0, 0, 0, 1);
  composed[3] = glm::dvec4(dvec3(trs.translation), 1.0);
  EXPECT_TRUE(sameBits(rt::trsMatrix(trs), composed));
  EXPECT_TRUE(sameBits(rt::trsInverse(trs) * rt::trsMatrix(trs), glm::dmat4(1.0)));
}
