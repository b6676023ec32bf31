// Cylinder and box intersection: hand-computed hits and misses in float and double, agreement
// with an independent double-precision reference, and spawned rays that must not re-hit.
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "box_intersect.h"
#include "cylinder_intersect.h"
#include "float_error.h"

using glm::dvec3;
using glm::vec3;

namespace {

template <class T>
constexpr T kInfT = std::numeric_limits<T>::infinity();
constexpr float kInf = std::numeric_limits<float>::infinity();

// The exact double value of a vector of T. GCC 12 at -O2 and above can drop the rounding from a
// double → float → double round trip it vectorises (the widened value comes out unrounded), which
// would feed a reference other values than the routine under test saw: widening in a function
// that is never inlined keeps the float values.
template <class T>
[[gnu::noinline]] dvec3 widen(const glm::vec<3, T>& v) {
  return dvec3(v);
}

// A tolerance of a few ULPs at the given magnitude.
template <class T>
T ulps(T magnitude, T count = 8) {
  return count * std::numeric_limits<T>::epsilon() * magnitude;
}

template <class T>
class CylinderTest : public ::testing::Test {};
template <class T>
class BoxTest : public ::testing::Test {};
using Precisions = ::testing::Types<float, double>;
TYPED_TEST_SUITE(CylinderTest, Precisions);
TYPED_TEST_SUITE(BoxTest, Precisions);

// The cylinder of radius 1 around the z axis from z = 0 to z = 2.
template <class T>
rt::CylinderHits<T> zCylinder(const glm::vec<3, T>& o, const glm::vec<3, T>& d, bool caps,
                              T tMax = kInfT<T>) {
  return rt::intersectCylinder<T>(o, d, glm::vec<3, T>(0, 0, 0), glm::vec<3, T>(0, 0, 2), T(1),
                                  caps, T(0), tMax);
}

// The box [−1, 1] × [−2, 2] × [−3, 3].
template <class T>
rt::BoxHits<T> testBox(const glm::vec<3, T>& o, const glm::vec<3, T>& d, T tMax = kInfT<T>) {
  return rt::intersectBox<T>(o, d, glm::vec<3, T>(-1, -2, -3), glm::vec<3, T>(1, 2, 3), T(0), tMax);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Cylinder, hand-computed

TYPED_TEST(CylinderTest, SideHitFromOutside) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  for (bool caps : {true, false}) {
    // Along x through the axis at z = 1: the side at x = −1 and x = 1.
    auto r = zCylinder<T>(V(-5, 0, 1), V(1, 0, 0), caps);
    ASSERT_EQ(r.count, 2);
    EXPECT_NEAR(r.t[0], T(4), ulps<T>(4));
    EXPECT_NEAR(r.t[1], T(6), ulps<T>(6));
    EXPECT_EQ(r.part[0], rt::kCylinderSide);
    EXPECT_EQ(r.part[1], rt::kCylinderSide);
    // Off the axis by 0.6: x = ±0.8 (a 3-4-5 triangle), t = 5 ∓ 0.8; a direction of length 2 halves
    // t.
    r = zCylinder<T>(V(-5, T(0.6), 1), V(2, 0, 0), caps);
    ASSERT_EQ(r.count, 2);
    EXPECT_NEAR(r.t[0], T(2.1), ulps<T>(8));
    EXPECT_NEAR(r.t[1], T(2.9), ulps<T>(8));
  }
}

TYPED_TEST(CylinderTest, FromInsideOnlyTheExit) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  for (bool caps : {true, false}) {
    const auto r = zCylinder<T>(V(T(0.5), 0, 1), V(-1, 0, 0), caps);
    ASSERT_EQ(r.count, 1);
    EXPECT_NEAR(r.t[0], T(1.5), ulps<T>(2));
    EXPECT_EQ(r.part[0], rt::kCylinderSide);
  }
  // Inside, heading up the axis: only the top cap.
  const auto up = zCylinder<T>(V(T(0.5), 0, 1), V(0, 0, 1), true);
  ASSERT_EQ(up.count, 1);
  EXPECT_EQ(up.t[0], T(1));
  EXPECT_EQ(up.part[0], rt::kCylinderTopCap);
  EXPECT_EQ(zCylinder<T>(V(T(0.5), 0, 1), V(0, 0, 1), false).count, 0);
}

TYPED_TEST(CylinderTest, ParallelToTheAxisInsideTheRadiusHitsOnlyTheCaps) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  auto r = zCylinder<T>(V(T(0.5), 0, -1), V(0, 0, 1), true);
  ASSERT_EQ(r.count, 2);
  EXPECT_EQ(r.t[0], T(1));
  EXPECT_EQ(r.t[1], T(3));
  EXPECT_EQ(r.part[0], rt::kCylinderBaseCap);
  EXPECT_EQ(r.part[1], rt::kCylinderTopCap);
  // Downwards with a direction of length 4: top first, t scaled by 1/4.
  r = zCylinder<T>(V(T(-0.3), T(0.7), 3), V(0, 0, -4), true);
  ASSERT_EQ(r.count, 2);
  EXPECT_EQ(r.t[0], T(0.25));
  EXPECT_EQ(r.t[1], T(0.75));
  EXPECT_EQ(r.part[0], rt::kCylinderTopCap);
  EXPECT_EQ(r.part[1], rt::kCylinderBaseCap);
  // The open tube has nothing for such a ray to hit; no NaN from the zero projected direction.
  EXPECT_EQ(zCylinder<T>(V(T(0.5), 0, -1), V(0, 0, 1), false).count, 0);
  EXPECT_EQ(zCylinder<T>(V(0, 0, -1), V(0, 0, 1), false).count, 0);
  r = zCylinder<T>(V(0, 0, -1), V(0, 0, 1), true);  // along the axis itself
  ASSERT_EQ(r.count, 2);
  EXPECT_EQ(r.t[0], T(1));
  EXPECT_EQ(r.t[1], T(3));
}

TYPED_TEST(CylinderTest, ParallelToTheAxisOutsideTheRadiusMisses) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  for (bool caps : {true, false}) {
    EXPECT_EQ(zCylinder<T>(V(T(1.5), 0, -1), V(0, 0, 1), caps).count, 0);
    EXPECT_EQ(zCylinder<T>(V(T(0.8), T(0.8), 5), V(0, 0, -1), caps).count, 0);  // |(0.8, 0.8)| > 1
  }
}

TYPED_TEST(CylinderTest, ThroughTheOpenEndOnlyTheFarWall) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  // x = −0.5 + t, z = 3 − t: crosses z = 2 at t = 1 (x = 0.5, inside the end), then the wall at
  // x = 1, t = 1.5 (z = 1.5). The root at x = −1 (t = −0.5, z = 3.5) lies behind and above.
  const auto open = zCylinder<T>(V(T(-0.5), 0, 3), V(1, 0, -1), false);
  ASSERT_EQ(open.count, 1);
  EXPECT_NEAR(open.t[0], T(1.5), ulps<T>(2));
  EXPECT_EQ(open.part[0], rt::kCylinderSide);
  const auto capped = zCylinder<T>(V(T(-0.5), 0, 3), V(1, 0, -1), true);
  ASSERT_EQ(capped.count, 2);
  EXPECT_NEAR(capped.t[0], T(1), ulps<T>(2));
  EXPECT_EQ(capped.part[0], rt::kCylinderTopCap);
  EXPECT_NEAR(capped.t[1], T(1.5), ulps<T>(2));
  EXPECT_EQ(capped.part[1], rt::kCylinderSide);
  // From below through the open base: x = 0.5 − t, z = −1 + 1.5t: the far wall at x = −1,
  // t = 1.5 (z = 1.25); the near root t = −0.5 lies behind, below the base.
  const auto below = zCylinder<T>(V(T(0.5), 0, -1), V(-1, 0, T(1.5)), false);
  ASSERT_EQ(below.count, 1);
  EXPECT_NEAR(below.t[0], T(1.5), ulps<T>(2));
}

TYPED_TEST(CylinderTest, TangentRayTouchesOnce) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  // Along y at x = 1: touches the side at (1, 0, 1), t = 5.
  const auto r = zCylinder<T>(V(1, -5, 1), V(0, 1, 0), true);
  ASSERT_GE(r.count, 1);
  EXPECT_NEAR(r.t[0], T(5), ulps<T>(5));
  EXPECT_EQ(r.part[0], rt::kCylinderSide);
  EXPECT_EQ(zCylinder<T>(V(T(1.001), -5, 1), V(0, 1, 0), true).count, 0);
  EXPECT_EQ(zCylinder<T>(V(T(1.001), -5, 1), V(0, 1, 0), false).count, 0);
}

TYPED_TEST(CylinderTest, PassingAboveTheTopMissesTheFiniteSide) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  for (bool caps : {true, false}) {
    // The infinite cylinder's roots t = 4, 6 lie at z = 2.5 (parallel to the caps) or
    // z = 2.3 ... 2.2 (descending slowly), above the top either way.
    EXPECT_EQ(zCylinder<T>(V(-5, 0, T(2.5)), V(1, 0, 0), caps).count, 0);
    EXPECT_EQ(zCylinder<T>(V(-5, 0, T(2.5)), V(1, 0, T(-0.05)), caps).count, 0);
    // Below the base likewise.
    EXPECT_EQ(zCylinder<T>(V(-5, 0, T(-0.1)), V(1, 0, 0), caps).count, 0);
  }
  // Descending faster, z = 4.5 − 0.5t: above the top where it crosses x = −1 (t = 4, z = 2.5),
  // through the top cap at t = 5 (x = 0), out of the side at x = 1, t = 6, z = 1.5.
  const auto open = zCylinder<T>(V(-5, 0, T(4.5)), V(1, 0, T(-0.5)), false);
  ASSERT_EQ(open.count, 1);
  EXPECT_NEAR(open.t[0], T(6), ulps<T>(6));
  EXPECT_EQ(open.part[0], rt::kCylinderSide);
  const auto capped = zCylinder<T>(V(-5, 0, T(4.5)), V(1, 0, T(-0.5)), true);
  ASSERT_EQ(capped.count, 2);
  EXPECT_NEAR(capped.t[0], T(5), ulps<T>(5));
  EXPECT_EQ(capped.part[0], rt::kCylinderTopCap);
  EXPECT_NEAR(capped.t[1], T(6), ulps<T>(6));
  EXPECT_EQ(capped.part[1], rt::kCylinderSide);
}

// Decision: a ray lying in a cap's plane is inside the closed slab, so it meets the side where
// it crosses the rim (twice), capped or not.
TYPED_TEST(CylinderTest, RayInACapPlaneMeetsTheRim) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  for (bool caps : {true, false}) {
    for (T z : {T(0), T(2)}) {
      const auto r = zCylinder<T>(V(-5, 0, z), V(1, 0, 0), caps);
      ASSERT_EQ(r.count, 2) << "caps " << caps << " z " << z;
      EXPECT_NEAR(r.t[0], T(4), ulps<T>(4));
      EXPECT_NEAR(r.t[1], T(6), ulps<T>(6));
      EXPECT_EQ(r.part[0], rt::kCylinderSide);
      EXPECT_TRUE(std::isfinite(r.t[0]) && std::isfinite(r.t[1]));
    }
  }
}

TYPED_TEST(CylinderTest, SegmentEndsCutHits) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  auto r = zCylinder<T>(V(-5, 0, 1), V(1, 0, 0), true, T(5));
  ASSERT_EQ(r.count, 1);
  EXPECT_NEAR(r.t[0], T(4), ulps<T>(4));
  r = rt::intersectCylinder<T>(V(-5, 0, 1), V(1, 0, 0), V(0, 0, 0), V(0, 0, 2), T(1), true, T(4.5),
                               kInfT<T>);
  ASSERT_EQ(r.count, 1);
  EXPECT_NEAR(r.t[0], T(6), ulps<T>(6));
  EXPECT_EQ(zCylinder<T>(V(-5, 0, 1), V(-1, 0, 0), true).count, 0);  // behind the origin
}

// Axis from (1, 2, 3) to (2, 4, 5): ŵ = (1, 2, 2)/3, length 3. p₁ = (2, −1, 0)/√5 and
// p₂ = ŵ × p₁ = (2, 4, −5)/(3√5) complete an orthonormal frame.
TYPED_TEST(CylinderTest, ObliqueAxisMatchesClosedForm) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  const dvec3 base(1, 2, 3), top(2, 4, 5), w = dvec3(1, 2, 2) / 3.0;
  const dvec3 p1 = dvec3(2, -1, 0) / std::sqrt(5.0), p2 = dvec3(2, 4, -5) / (3.0 * std::sqrt(5.0));
  const auto cyl = [&](const dvec3& o, const dvec3& d, bool caps) {
    return rt::intersectCylinder<T>(V(o), V(d), V(base), V(top), T(1), caps, T(0), kInfT<T>);
  };
  const T tol = std::is_same_v<T, float> ? T(2e-5) : T(1e-12);
  for (bool caps : {true, false}) {
    // Perpendicular to the axis through its midpoint (1.5, 3, 4) at t = 5, |d| = √5: the side is
    // 1/√5 away in t on either side.
    auto r = cyl(dvec3(-8.5, 8, 4), dvec3(2, -1, 0), caps);
    ASSERT_EQ(r.count, 2);
    EXPECT_NEAR(r.t[0], T(5 - 1 / std::sqrt(5.0)), tol);
    EXPECT_NEAR(r.t[1], T(5 + 1 / std::sqrt(5.0)), tol);
    EXPECT_EQ(r.part[0], rt::kCylinderSide);
    EXPECT_EQ(r.part[1], rt::kCylinderSide);
    // Along p₂ at axial distance 1, 0.6 off the axis along p₁: chord half-length 0.8.
    r = cyl(base + 1.0 * w + 0.6 * p1 - 5.0 * p2, p2, caps);
    ASSERT_EQ(r.count, 2);
    EXPECT_NEAR(r.t[0], T(4.2), tol);
    EXPECT_NEAR(r.t[1], T(5.8), tol);
  }
  // Parallel to the axis 0.5 from it, from one axis length before the base: caps at t = 1, 2.
  auto r = cyl(base - dvec3(1, 2, 2) + 0.5 * p1, dvec3(1, 2, 2), true);
  ASSERT_EQ(r.count, 2);
  EXPECT_NEAR(r.t[0], T(1), tol);
  EXPECT_NEAR(r.t[1], T(2), tol);
  EXPECT_EQ(r.part[0], rt::kCylinderBaseCap);
  EXPECT_EQ(r.part[1], rt::kCylinderTopCap);
  EXPECT_EQ(cyl(base - dvec3(1, 2, 2) + 0.5 * p1, dvec3(1, 2, 2), false).count, 0);
  EXPECT_EQ(cyl(base - dvec3(1, 2, 2) + 1.5 * p1, dvec3(1, 2, 2), true).count, 0);
  // Oblique through both caps: d = (1, 2, 2) + 0.1·(2, −1, 0) has axial speed 3, so it crosses
  // the base plane at t = 1 (0.3 off the axis) and the top plane at t = 2 (0.3 + 0.1√5 off it).
  const dvec3 d = dvec3(1, 2, 2) + 0.1 * dvec3(2, -1, 0);
  r = cyl(base + 0.3 * p1 - d, d, true);
  ASSERT_EQ(r.count, 2);
  EXPECT_NEAR(r.t[0], T(1), tol);
  EXPECT_NEAR(r.t[1], T(2), tol);
  EXPECT_EQ(r.part[0], rt::kCylinderBaseCap);
  EXPECT_EQ(r.part[1], rt::kCylinderTopCap);
  // More sideways, d = (1, 2, 2) + p₁ (|d⊥| = 1 along p₁, axial speed 3), through the base
  // 0.3 off the axis at t = 1: it reaches the radius at t = 1.7, axial coordinate 2.1 < 3.
  const dvec3 d2 = dvec3(1, 2, 2) + 1.0 * p1;
  r = cyl(base + 0.3 * p1 - d2, d2, true);
  ASSERT_EQ(r.count, 2);
  EXPECT_NEAR(r.t[0], T(1), tol);
  EXPECT_EQ(r.part[0], rt::kCylinderBaseCap);
  EXPECT_NEAR(r.t[1], T(1.7), tol);
  EXPECT_EQ(r.part[1], rt::kCylinderSide);
}

TYPED_TEST(CylinderTest, NormalsAreOutwardAndUnit) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  const V base(1, 2, 3), top(2, 4, 5);
  const V w = glm::normalize(top - base);
  const T tol = ulps<T>(T(1), T(16));
  std::mt19937 rng(3);
  std::uniform_real_distribution<T> uniform(T(-1), T(1));
  for (int i = 0; i < 1000; ++i) {
    const V target = (base + top) * T(0.5) + V(uniform(rng), uniform(rng), uniform(rng));
    const V o =
        target - T(6) * glm::normalize(V(uniform(rng), uniform(rng), uniform(rng)) + V(T(0.01)));
    const auto r = rt::intersectCylinder<T>(o, target - o, base, top, T(0.7), true, T(0), kInfT<T>);
    for (int k = 0; k < r.count; ++k) {
      const V p =
          rt::projectOntoCylinder<T>(o + r.t[k] * (target - o), base, top, T(0.7), r.part[k]);
      const V n = rt::cylinderNormal<T>(p, base, top, T(0.7), r.part[k]);
      EXPECT_NEAR(glm::length(n), T(1), tol);
      const V centre = base + glm::dot(p - base, w) * w;  // the axis point nearest p
      if (r.part[k] == rt::kCylinderSide) {
        EXPECT_NEAR(glm::dot(n, w), T(0), tol);
        EXPECT_GT(glm::dot(n, p - centre), T(0));
      } else {
        EXPECT_NEAR(glm::dot(n, w), r.part[k] == rt::kCylinderTopCap ? T(1) : T(-1), tol);
      }
      EXPECT_GT(glm::dot(n, p - (base + top) * T(0.5)), T(0));  // away from the centre
    }
  }
  EXPECT_EQ(rt::cylinderNormal<T>(V(0, 1, 1), V(0), V(0, 0, 2), T(1), rt::kCylinderSide),
            V(0, 1, 0));
  EXPECT_EQ(rt::cylinderNormal<T>(V(0, 0, 0), V(0), V(0, 0, 2), T(1), rt::kCylinderBaseCap),
            V(0, 0, -1));
  EXPECT_EQ(rt::cylinderNormal<T>(V(0, 0, 2), V(0), V(0, 0, 2), T(1), rt::kCylinderTopCap),
            V(0, 0, 1));
}

// Distance to the axis and axial coordinate are measured in double (long double for a double
// projection): the projected point must be within a few ULPs of its coordinates' magnitude.
TYPED_TEST(CylinderTest, ProjectionPutsPointsOnTheSurface) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  using W = long double;
  std::mt19937 rng(5);
  std::uniform_real_distribution<T> uniform(T(-1), T(1));
  for (T shift : {T(0), T(100), T(1e4)}) {
    const V base = V(1, 2, 3) + V(shift, -shift, T(0.5) * shift), top = base + V(1, 2, 2);
    const T radius = T(0.8);
    const W ax = W(top.x) - W(base.x), ay = W(top.y) - W(base.y), az = W(top.z) - W(base.z);
    const W len = std::sqrt(ax * ax + ay * ay + az * az);
    T worstSide = 0, worstCap = 0;
    for (int i = 0; i < 2000; ++i) {
      const uint8_t part = uint8_t(i % 3);
      const V p = base + (T(0.5) + T(0.6) * uniform(rng)) * (top - base) +
                  V(uniform(rng), uniform(rng), uniform(rng));
      const V q = rt::projectOntoCylinder<T>(p, base, top, radius, part);
      const W gx = W(q.x) - W(base.x), gy = W(q.y) - W(base.y), gz = W(q.z) - W(base.z);
      const W s = (gx * ax + gy * ay + gz * az) / len;
      const T scale = std::max({std::abs(q.x), std::abs(q.y), std::abs(q.z)});
      // an ULP (up to 2) of the coordinates
      const T unit = std::numeric_limits<T>::epsilon() * scale;
      if (part == rt::kCylinderSide) {
        const W rho = std::sqrt(std::max(W(0), gx * gx + gy * gy + gz * gz - s * s));
        worstSide = std::max(worstSide, T(std::abs(rho - W(radius))) / unit);
      } else {
        const W target = part == rt::kCylinderBaseCap ? W(0) : len;
        worstCap = std::max(worstCap, T(std::abs(s - target)) / unit);
      }
    }
    EXPECT_LE(worstSide, T(4)) << "shift " << shift;
    EXPECT_LE(worstCap, T(4)) << "shift " << shift;
  }
  // Axis-aligned: a cap point's axial coordinate is set exactly.
  const V q = rt::projectOntoCylinder<T>(V(T(0.3), T(0.2), T(2.0001)), V(0), V(0, 0, 2), T(1),
                                         rt::kCylinderTopCap);
  EXPECT_EQ(q.z, T(2));
  const V side =
      rt::projectOntoCylinder<T>(V(T(1.01), 0, 1), V(0), V(0, 0, 2), T(1), rt::kCylinderSide);
  EXPECT_EQ(side, V(1, 0, 1));
}

// A side point on the axis itself has no radial direction: the normal is some unit vector
// perpendicular to the axis, and the projection puts the point that far from the axis. Axes along
// the coordinates, where the point's radial offset is exactly zero (each sign, each helper axis).
TYPED_TEST(CylinderTest, SidePointOnTheAxisGetsAPerpendicularDirection) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  const T tol = ulps(T(4));
  for (const V axis : {V(0, 3, 0), V(2, 0, 0), V(0, 0, -1), V(-1, 0, 0)}) {
    SCOPED_TRACE(::testing::Message() << axis.x << " " << axis.y << " " << axis.z);
    const V base(1, 2, 3), top = base + axis, w = glm::normalize(axis);
    const V onAxis = base + T(0.5) * axis;
    const V n = rt::cylinderNormal<T>(onAxis, base, top, T(0.5), rt::kCylinderSide);
    EXPECT_NEAR(glm::length(n), T(1), tol);
    EXPECT_NEAR(glm::dot(n, w), T(0), tol);
    const V q = rt::projectOntoCylinder<T>(onAxis, base, top, T(0.5), rt::kCylinderSide);
    const V g = q - onAxis;
    EXPECT_NEAR(glm::length(g), T(0.5), tol);  // moved out to the radius
    EXPECT_NEAR(glm::dot(g, w), T(0), tol);    // at the same axial coordinate
  }
}

// ---------------------------------------------------------------------------------------------
// Box, hand-computed

TYPED_TEST(BoxTest, ThroughEachPairOfFaces) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  struct Case {
    V o, d;
    T t0, t1;
    uint8_t f0, f1;
  };
  const Case cases[] = {
      {V(-5, 0, 0), V(1, 0, 0), 4, 6, 0, 1},      {V(5, 0, 0), V(-1, 0, 0), 4, 6, 1, 0},
      {V(0, -5, 0), V(0, 1, 0), 3, 7, 2, 3},      {V(0, 5, 0), V(0, -2, 0), 1.5, 3.5, 3, 2},
      {V(0, 0, -5), V(0, 0, 1), 2, 8, 4, 5},      {V(0.5, 1, 5), V(0, 0, -1), 2, 8, 5, 4},
      {V(-3, 0, 0), V(1, 0.8, 0), 2, 2.5, 0, 3},   // in through −x, out through +y
      {V(0, -4, 2), V(0.125, 1, -1), 2, 5, 2, 4},  // in through −y (z = 0), out through −z
  };
  for (const Case& c : cases) {
    const auto r = testBox<T>(c.o, c.d);
    ASSERT_EQ(r.count, 2);
    EXPECT_NEAR(r.t[0], c.t0, ulps<T>(c.t0));
    EXPECT_NEAR(r.t[1], c.t1, ulps<T>(c.t1));
    EXPECT_EQ(r.face[0], c.f0);
    EXPECT_EQ(r.face[1], c.f1);
  }
}

TYPED_TEST(BoxTest, FromInsideOnlyTheExit) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  auto r = testBox<T>(V(0, 0, 0), V(0, 0, 1));
  ASSERT_EQ(r.count, 1);
  EXPECT_EQ(r.t[0], T(3));
  EXPECT_EQ(r.face[0], 5);
  r = testBox<T>(V(T(0.5), 0, 0), V(-1, 1, 0));
  ASSERT_EQ(r.count, 1);
  EXPECT_EQ(r.t[0], T(1.5));
  EXPECT_EQ(r.face[0], 0);
}

// Decision: the box is closed. A ray in a face's plane, parallel to it, is inside that slab and
// hits the box where it crosses the neighbouring faces; one just outside the plane misses.
TYPED_TEST(BoxTest, GrazingInAFacePlaneCountsAsInside) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  for (const V d : {V(0, 1, 0), V(T(-0.0), 1, T(-0.0))}) {
    auto r = testBox<T>(V(1, -5, 0), d);  // in the plane x = max.x, across the face along y
    ASSERT_EQ(r.count, 2);
    EXPECT_EQ(r.t[0], T(3));
    EXPECT_EQ(r.t[1], T(7));
    EXPECT_EQ(r.face[0], 2);
    EXPECT_EQ(r.face[1], 3);
    r = testBox<T>(V(1, 0, 0), d);  // starting on the face itself: only the exit
    ASSERT_EQ(r.count, 1);
    EXPECT_EQ(r.t[0], T(2));
    EXPECT_EQ(r.face[0], 3);
    r = testBox<T>(V(-1, -5, 0), d);  // the opposite face's plane
    ASSERT_EQ(r.count, 2);
    EXPECT_EQ(r.face[0], 2);
    EXPECT_EQ(testBox<T>(V(std::nextafter(T(1), T(2)), -5, 0), d).count, 0);
    EXPECT_EQ(testBox<T>(V(std::nextafter(T(-1), T(-2)), -5, 0), d).count, 0);
  }
  // Along an edge (in the planes x = max.x and y = max.y at once).
  auto r = testBox<T>(V(1, 2, -5), V(0, 0, 1));
  ASSERT_EQ(r.count, 2);
  EXPECT_EQ(r.t[0], T(2));
  EXPECT_EQ(r.t[1], T(8));
  EXPECT_EQ(r.face[0], 4);
  EXPECT_EQ(r.face[1], 5);
  // The origin on the face, the direction in its plane and tiny along the others: still no NaN.
  r = testBox<T>(V(1, 0, 0), V(0, std::numeric_limits<T>::denorm_min(), 0));
  ASSERT_EQ(r.count, 0);  // the exit overflows to t = ∞, outside (0, ∞)
  r = testBox<T>(V(1, 0, 0), V(0, 1, std::numeric_limits<T>::denorm_min()));
  ASSERT_EQ(r.count, 1);
  EXPECT_EQ(r.t[0], T(2));
}

TYPED_TEST(BoxTest, ThroughAnEdgeAndACorner) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  // Through the edge x = −1, y = −2 at t = 2 (x and y tie: the lower axis, −x, is reported).
  auto r = testBox<T>(V(-3, -4, 0), V(1, 1, 0));
  ASSERT_EQ(r.count, 2);
  EXPECT_EQ(r.t[0], T(2));
  EXPECT_EQ(r.face[0], 0);
  EXPECT_EQ(r.t[1], T(4));
  EXPECT_EQ(r.face[1], 1);
  // Through the corner (−1, −2, −3) at t = 1; out through +x at t = 3.
  r = testBox<T>(V(-2, -3, -4), V(1, 1, 1));
  ASSERT_EQ(r.count, 2);
  EXPECT_EQ(r.t[0], T(1));
  EXPECT_EQ(r.face[0], 0);
  EXPECT_EQ(r.t[1], T(3));
  EXPECT_EQ(r.face[1], 1);
  // Touching only the edge x = 1, y = 2 from outside: entry and exit coincide at t = 1.
  r = testBox<T>(V(0, 3, 0), V(1, -1, 0));
  ASSERT_EQ(r.count, 2);
  EXPECT_EQ(r.t[0], T(1));
  EXPECT_EQ(r.t[1], T(1));
  EXPECT_EQ(r.face[0], 3);
  EXPECT_EQ(r.face[1], 1);
  // Just past that edge: a miss.
  EXPECT_EQ(testBox<T>(V(T(std::ldexp(1.0, -20)), 3, 0), V(1, -1, 0)).count, 0);
}

TYPED_TEST(BoxTest, Misses) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  EXPECT_EQ(testBox<T>(V(-5, 3, 0), V(1, 0, 0)).count, 0);          // parallel, beside the box
  EXPECT_EQ(testBox<T>(V(-5, 0, 0), V(-1, 0, 0)).count, 0);         // pointing away
  EXPECT_EQ(testBox<T>(V(-5, 0, 0), V(1, 1, 0)).count, 0);          // slab intervals disjoint
  EXPECT_EQ(testBox<T>(V(-5, 0, 0), V(1, 0, 0), T(3.5)).count, 0);  // the segment ends before it
  EXPECT_EQ(testBox<T>(V(-5, 0, 0), V(0, 0, 0)).count, 0);          // no direction at all
  auto r = testBox<T>(V(-5, 0, 0), V(1, 0, 0), T(5));
  ASSERT_EQ(r.count, 1);
  EXPECT_EQ(r.t[0], T(4));
  r = rt::intersectBox<T>(V(-5, 0, 0), V(1, 0, 0), V(-1, -2, -3), V(1, 2, 3), T(4), kInfT<T>);
  ASSERT_EQ(r.count, 1);  // tMin is exclusive
  EXPECT_EQ(r.t[0], T(6));
}

TYPED_TEST(BoxTest, AxisParallelDirectionsWithZeroComponents) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  const T z = T(-0.0);
  for (int axis = 0; axis < 3; ++axis) {
    for (T sign : {T(1), T(-1)}) {
      V d(z, T(0), z);
      d[axis] = sign;
      V o(T(0.5), T(-1.5), T(2.5));
      o[axis] = -sign * T(10);
      const auto r = testBox<T>(o, d);
      ASSERT_EQ(r.count, 2);
      const T half = T(axis + 1);  // half-extent 1, 2, 3
      EXPECT_EQ(r.t[0], T(10) - half);
      EXPECT_EQ(r.t[1], T(10) + half);
      EXPECT_EQ(r.face[0], uint8_t(2 * axis + (sign > 0 ? 0 : 1)));
      EXPECT_EQ(r.face[1], uint8_t(2 * axis + (sign > 0 ? 1 : 0)));
    }
  }
}

TYPED_TEST(BoxTest, NormalsAndProjection) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  const V mn(-1, -2, -3), mx(1, 2, 3);
  for (uint8_t face = 0; face < 6; ++face) {
    const V n = rt::boxNormal<T>(face);
    EXPECT_EQ(glm::dot(n, n), T(1));
    const V p = rt::projectOntoBox<T>(V(T(0.3), T(-2.2), T(2.9)) * T(1.01), mn, mx, face);
    const int axis = face / 2;
    EXPECT_EQ(p[axis], (face & 1) ? mx[axis] : mn[axis]);
    EXPECT_GT(glm::dot(n, p), T(0));  // outward: away from the centre
    for (int j = 0; j < 3; ++j) {
      EXPECT_GE(p[j], mn[j]);
      EXPECT_LE(p[j], mx[j]);
    }
  }
  EXPECT_EQ(rt::boxNormal<T>(3), V(0, 1, 0));
  EXPECT_EQ(rt::projectOntoBox<T>(V(T(0.25), T(1.9999), T(-1)), mn, mx, 3), V(T(0.25), 2, -1));
}

// ---------------------------------------------------------------------------------------------
// Agreement with an independent reference: the textbook formulas in double, in an orthonormal
// frame for the cylinder and face by face for the box. Rays whose reference hits lie near a rim,
// an edge, a tangency or the origin are ambiguous within rounding and skipped.

namespace {

struct RefHit {
  double t;
  int part;
};

// All hits of the line o + t·d (any t), sorted; `ambiguous` when one is within `margin` of a
// boundary between parts, of a tangency or of a parallel configuration.
std::vector<RefHit> referenceCylinder(const dvec3& o, const dvec3& d, const dvec3& base,
                                      const dvec3& top, double r, bool caps, double margin,
                                      bool& ambiguous) {
  std::vector<RefHit> hits;
  const double len = glm::length(top - base);
  const dvec3 w = (top - base) / len;
  const dvec3 helper = std::abs(w.x) < 0.6 ? dvec3(1, 0, 0) : dvec3(0, 1, 0);
  const dvec3 u1 = glm::normalize(glm::cross(w, helper)), u2 = glm::cross(w, u1);
  const dvec3 lo(glm::dot(o - base, u1), glm::dot(o - base, u2), glm::dot(o - base, w));
  const dvec3 ld(glm::dot(d, u1), glm::dot(d, u2), glm::dot(d, w));
  const double dd = glm::dot(d, d);
  ambiguous = false;
  const double A = ld.x * ld.x + ld.y * ld.y;
  if (A > 1e-6 * dd) {
    const double B = 2 * (lo.x * ld.x + lo.y * ld.y), C = lo.x * lo.x + lo.y * lo.y - r * r;
    const double closest = std::sqrt(std::max(0.0, C + r * r - B * B / (4 * A)));
    if (std::abs(closest - r) < margin) ambiguous = true;
    const double disc = B * B - 4 * A * C;
    if (disc >= 0) {
      for (double sgn : {-1.0, 1.0}) {
        const double t = (-B + sgn * std::sqrt(disc)) / (2 * A);
        const double z = lo.z + t * ld.z;
        if (std::abs(z) < margin || std::abs(z - len) < margin) ambiguous = true;
        if (z >= 0 && z <= len) hits.push_back({t, rt::kCylinderSide});
      }
    }
  } else if (A > 0) {
    ambiguous = true;
  }
  if (caps) {
    if (std::abs(ld.z) > 1e-6 * std::sqrt(dd)) {
      for (int cap = 1; cap <= 2; ++cap) {
        const double t = ((cap == 1 ? 0.0 : len) - lo.z) / ld.z;
        const double x = lo.x + t * ld.x, y = lo.y + t * ld.y;
        const double rho = std::sqrt(x * x + y * y);
        if (std::abs(rho - r) < margin) ambiguous = true;
        if (rho <= r) hits.push_back({t, cap});
      }
    } else {
      ambiguous = true;
    }
  }
  std::sort(hits.begin(), hits.end(), [](const RefHit& a, const RefHit& b) { return a.t < b.t; });
  return hits;
}

std::vector<RefHit> referenceBox(const dvec3& o, const dvec3& d, const dvec3& mn, const dvec3& mx,
                                 double margin, bool& ambiguous) {
  std::vector<RefHit> hits;
  ambiguous = false;
  for (int face = 0; face < 6; ++face) {
    const int i = face / 2;
    if (std::abs(d[i]) < 1e-6 * glm::length(d)) {
      ambiguous = true;
      continue;
    }
    const double t = (((face & 1) ? mx[i] : mn[i]) - o[i]) / d[i];
    const dvec3 p = o + t * d;
    bool inside = true;
    for (int j = 0; j < 3; ++j) {
      if (j == i) continue;
      if (std::abs(p[j] - mn[j]) < margin || std::abs(p[j] - mx[j]) < margin) ambiguous = true;
      if (p[j] < mn[j] || p[j] > mx[j]) inside = false;
    }
    if (inside) hits.push_back({t, face});
  }
  std::sort(hits.begin(), hits.end(), [](const RefHit& a, const RefHit& b) { return a.t < b.t; });
  return hits;
}

// Keeps the reference hits with t > 0; ambiguous when one is within `margin` of the origin.
std::vector<RefHit> ahead(const std::vector<RefHit>& hits, double margin, bool& ambiguous) {
  std::vector<RefHit> kept;
  for (const RefHit& h : hits) {
    if (std::abs(h.t) < margin) ambiguous = true;
    if (h.t > 0) kept.push_back(h);
  }
  return kept;
}

}  // namespace

TYPED_TEST(CylinderTest, MatchesIndependentReference) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const dvec3 base(1, 2, 3), top(1.5, 4.5, 2.2);
  const double radius = 0.7;
  // The roots carry a few roundings (ε) of coefficients of scale |o − base|² ≤ 100, magnified by at
  // most 1/(half-chord) ≤ 1/0.012 at the 1e-4 tangency margin: ~1e-12 in double (measured 1.4e-14).
  // Float keeps 1e-4 (measured 1.1e-6): its inputs' rounding to float moves the roots by more.
  const double tolerance = std::is_same_v<T, float> ? 1e-4 : 1e-11;
  int compared = 0, hits = 0, mismatches = 0;
  for (int i = 0; i < 20000; ++i) {
    const bool caps = i % 2 == 0;
    const dvec3 target = 0.5 * (base + top) + 1.8 * dvec3(uniform(rng), uniform(rng), uniform(rng));
    const dvec3 origin =
        target + (i % 5 == 0 ? 0.5 : 5.0) * dvec3(uniform(rng), uniform(rng), uniform(rng));
    // The ray as T sees it; the reference takes exactly those values.
    const V o(origin), d(target - origin);
    bool ambiguous = false, near0 = false;
    const auto ref = ahead(referenceCylinder(widen(o), widen(d), widen(V(base)), widen(V(top)),
                                             double(T(radius)), caps, 1e-4, ambiguous),
                           1e-4, near0);
    if (ambiguous || near0) continue;
    const auto r = rt::intersectCylinder<T>(o, d, V(base), V(top), T(radius), caps, T(0), kInfT<T>);
    ++compared;
    hits += r.count;
    bool same = r.count == int(ref.size());
    for (int k = 0; same && k < r.count; ++k)
      same = std::abs(double(r.t[k]) - ref[k].t) <= tolerance * (1 + ref[k].t) &&
             r.part[k] == ref[k].part;
    if (!same) ++mismatches;
  }
  EXPECT_GT(compared, 15000);
  EXPECT_GT(hits, 5000);
  EXPECT_EQ(mismatches, 0);
}

TYPED_TEST(BoxTest, MatchesIndependentReference) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const dvec3 mn(-1, 0.5, 2), mx(0.5, 2, 2.75);
  // A face's t is one subtraction and one division (or a reciprocal's product) in both: in double
  // an ULP or two of t ≤ 10, within 1e-13; float keeps 1e-5 for its inputs' rounding (measured
  // 9e-8).
  const double tolerance = std::is_same_v<T, float> ? 1e-5 : 1e-13;
  int compared = 0, hits = 0, mismatches = 0;
  for (int i = 0; i < 20000; ++i) {
    const dvec3 target = 0.5 * (mn + mx) + 1.2 * dvec3(uniform(rng), uniform(rng), uniform(rng));
    const dvec3 origin =
        target + (i % 5 == 0 ? 0.5 : 5.0) * dvec3(uniform(rng), uniform(rng), uniform(rng));
    const V o(origin), d(target - origin);
    bool ambiguous = false, near0 = false;
    const auto ref = ahead(
        referenceBox(widen(o), widen(d), widen(V(mn)), widen(V(mx)), 1e-4, ambiguous), 1e-4, near0);
    if (ambiguous || near0) continue;
    const auto r = rt::intersectBox<T>(o, d, V(mn), V(mx), T(0), kInfT<T>);
    ++compared;
    hits += r.count;
    bool same = r.count == int(ref.size());
    for (int k = 0; same && k < r.count; ++k)
      same = std::abs(double(r.t[k]) - ref[k].t) <= tolerance * (1 + ref[k].t) &&
             r.face[k] == ref[k].part;
    if (!same) ++mismatches;
  }
  EXPECT_GT(compared, 15000);
  EXPECT_GT(hits, 5000);
  EXPECT_EQ(mismatches, 0);
}

// ---------------------------------------------------------------------------------------------
// Origins on the surface or off it along the normal by ±1e-8 … 1e-3 (so also much closer than a
// spawned ray's offset), rounded to float: whatever float hit is accepted must be a real hit
// ahead of the origin, never one a hair behind it that rounding moved forwards. Points stay clear
// of rims and edges (by 1e-3 plus the origin's rounding), where the nearest hit may legitimately
// be on the neighbouring part, and directions clear of grazing (|cos| > 0.01).

namespace {

struct SurfaceSample {
  dvec3 p, n;
};

class NearSurfaceOrigins : public ::testing::TestWithParam<float> {};

// How far samples stay from rims and edges: 1e-3 plus the rounding of a float origin there.
double clearance(float shift) {
  return 1e-3 + 8.0 * double(std::numeric_limits<float>::epsilon()) * std::abs(shift);
}

template <class Sample, class Intersect, class Reference>
void checkNearSurfaceOrigins(Sample sample, Intersect intersect, Reference reference,
                             double scale) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  int tested = 0, behind = 0, unmatched = 0;
  for (int i = 0; i < 20000; ++i) {
    const SurfaceSample s = sample(rng);
    dvec3 w(uniform(rng), uniform(rng), uniform(rng));
    if (glm::length(w) < 1e-3) continue;
    w = glm::normalize(w);
    if (std::abs(glm::dot(w, s.n)) < 0.01) continue;
    const double magnitude = std::pow(10.0, -8 + 2.5 * (uniform(rng) + 1));  // 1e-8 … 1e-3
    const double sign = uniform(rng);
    const double eps = i % 4 == 0 ? 0.0 : std::copysign(magnitude, sign);
    const vec3 o(s.p + eps * scale * s.n), d(w);
    bool ambiguous = false;
    const std::vector<RefHit> ref = reference(widen(o), widen(d), ambiguous);
    if (ambiguous) continue;
    ++tested;
    const auto r = intersect(o, d);
    for (int k = 0; k < r.count; ++k) {
      const RefHit* nearest = nullptr;
      for (const RefHit& h : ref)
        if (!nearest || std::abs(h.t - r.t[k]) < std::abs(nearest->t - r.t[k])) nearest = &h;
      if (!nearest || std::abs(nearest->t - r.t[k]) > 1e-3)
        ++unmatched;
      else if (nearest->t <= 0)
        ++behind;
    }
  }
  EXPECT_GT(tested, 10000);
  EXPECT_EQ(behind, 0);
  EXPECT_EQ(unmatched, 0);
}

}  // namespace

TEST_P(NearSurfaceOrigins, CylinderNeverAcceptsAHitBehind) {
  const float shift = GetParam();
  const vec3 base = vec3(shift, -shift, 0.5f * shift) + vec3(0.2f, 0.1f, -0.3f),
             top = base + vec3(0.6f, -1.1f, 0.8f);
  const float radius = 0.5f;
  const dvec3 b = widen(base), t = widen(top);
  const double len = glm::length(t - b);
  const dvec3 w = (t - b) / len;
  const dvec3 u1 = glm::normalize(glm::cross(w, dvec3(1, 0, 0))), u2 = glm::cross(w, u1);
  const double clear = clearance(shift);
  for (bool caps : {true, false}) {
    SCOPED_TRACE(caps ? "capped" : "open");
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const auto sample = [&](std::mt19937& rng) {
      const double phi = 6.283185307179586 * unit(rng);
      const dvec3 radial = std::cos(phi) * u1 + std::sin(phi) * u2;
      const int part = caps ? int(unit(rng) * 3) : 0;
      if (part == 0) {
        const double s = clear + (len - 2 * clear) * unit(rng);
        return SurfaceSample{b + s * w + double(radius) * radial, radial};
      }
      const double rho = (double(radius) - clear) * std::sqrt(unit(rng));
      return part == 1 ? SurfaceSample{b + rho * radial, -w} : SurfaceSample{t + rho * radial, w};
    };
    const auto intersect = [&](const vec3& o, const vec3& d) {
      return rt::intersectCylinder<float>(o, d, base, top, radius, caps, 0.0f, kInf);
    };
    const auto reference = [&](const dvec3& o, const dvec3& d, bool& ambiguous) {
      return referenceCylinder(o, d, b, t, double(radius), caps, 1e-4, ambiguous);
    };
    checkNearSurfaceOrigins(sample, intersect, reference, 1.0 + std::abs(double(shift)) * 1e-6);
  }
}

TEST_P(NearSurfaceOrigins, BoxNeverAcceptsAHitBehind) {
  const float shift = GetParam();
  const vec3 mn = vec3(shift, -shift, 0.5f * shift) + vec3(-0.9f, -0.4f, 0.1f),
             mx = mn + vec3(1.3f, 0.7f, 1.1f);
  const dvec3 a = widen(mn), c = widen(mx);
  const double clear = clearance(shift);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto sample = [&](std::mt19937& rng) {
    const int face = int(unit(rng) * 6) % 6, i = face / 2;
    dvec3 p;
    for (int j = 0; j < 3; ++j) p[j] = a[j] + clear + (c[j] - a[j] - 2 * clear) * unit(rng);
    p[i] = (face & 1) ? c[i] : a[i];
    dvec3 n(0);
    n[i] = (face & 1) ? 1 : -1;
    return SurfaceSample{p, n};
  };
  const auto intersect = [&](const vec3& o, const vec3& d) {
    return rt::intersectBox<float>(o, d, mn, mx, 0.0f, kInf);
  };
  const auto reference = [&](const dvec3& o, const dvec3& d, bool& ambiguous) {
    return referenceBox(o, d, a, c, 1e-4, ambiguous);
  };
  checkNearSurfaceOrigins(sample, intersect, reference, 1.0 + std::abs(double(shift)) * 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Offsets, NearSurfaceOrigins, ::testing::Values(0.0f, 1e2f, 1e4f));

// ---------------------------------------------------------------------------------------------
// Spawned rays, as for the sphere in sphere_plane_intersect_test.cpp: a ray from outside finds a
// point on the shape; the point is recomputed in double, projected onto its part and rounded to
// float, with pError = γ₂·|p| (the rounding to float) plus the double computation's own error; a
// ray leaving it from rt::offsetRayOrigin(p, pError, n, w) must never re-hit the shape when it
// leaves outwards, and must find exactly one exit when it goes inwards clear of grazing (|cos| >
// 0.01).
//
// Outward rays need no exclusion: the offset puts the origin outside the infinite cylinder (or
// beyond the cap's plane, or the face's plane) and the ray moves away from it, so that part's
// interval, and with it the solid's, lies behind the origin. Inward rays from points near a rim
// or edge are left out, because such a ray may leave through the adjoining part (the cap plane
// for a side point, the cylinder for a cap point, the neighbouring face for a box point) almost
// at once. The offset moves the origin off the point's own part only; its distance to the
// adjoining part is known only to the point's rounding error (4·n₁(pError) covers it), and a
// cylinder hit closer than the routine's own error bound (about 1e-5 of the cylinder's size in
// float) is rightly rejected as within its error of 0. So the band is 4·n₁(pError) for the box,
// whose hits are exact to two roundings, and 4·n₁(pError) + 1e-4·(length + radius) for the
// cylinder; inside it an exit at t ≈ 0 is correctly reported as nothing.

namespace {

vec3 roundingError(const dvec3& p, const dvec3& magnitude) {
  return vec3(double(rt::gamma<float>(2)) * glm::abs(p) + rt::gamma<double>(16) * magnitude);
}

float norm1(const vec3& v) { return std::abs(v.x) + std::abs(v.y) + std::abs(v.z); }

struct SpawnTally {
  int outward = 0, inward = 0, reHits = 0, missedExits = 0;
};

void expectClean(const SpawnTally& tally) {
  EXPECT_GT(tally.outward, 5000);
  EXPECT_GT(tally.inward, 3000);
  EXPECT_EQ(tally.reHits, 0);
  EXPECT_EQ(tally.missedExits, 0);
}

}  // namespace

class SpawnedRays : public ::testing::TestWithParam<float> {};

TEST_P(SpawnedRays, NeverReHitTheirCylinder) {
  const float shift = GetParam();
  const vec3 at(shift, shift * 0.5f, -shift);
  const vec3 base = at + vec3(0.3f, -0.2f, 0.1f), top = base + vec3(0.5f, 1.2f, -0.7f);
  const float radius = 0.6f;
  const dvec3 b = widen(base), t = widen(top);
  const double len = glm::length(t - b);
  const dvec3 w = (t - b) / len;
  const vec3 centre = 0.5f * (base + top);
  for (bool caps : {true, false}) {
    SCOPED_TRACE(caps ? "capped" : "open");
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
    SpawnTally tally;
    int sideExits = 0, openEnds = 0;
    for (int i = 0; i < 40000; ++i) {
      vec3 dir(uniform(rng), uniform(rng), uniform(rng));
      if (glm::length(dir) < 1e-3f) continue;
      const vec3 origin = centre + 4.0f * glm::normalize(dir);
      const vec3 target = centre + 0.8f * vec3(uniform(rng), uniform(rng), uniform(rng));
      const vec3 d = glm::normalize(target - origin);
      const auto first =
          rt::intersectCylinder<float>(origin, d, base, top, radius, caps, 0.0f, kInf);
      if (first.count == 0) continue;
      const uint8_t part = first.part[0];
      dvec3 pd = widen(origin) + double(first.t[0]) * widen(d);
      pd = rt::projectOntoCylinder<double>(pd, b, t, double(radius), part);
      const vec3 p(pd);
      const vec3 pError = roundingError(pd, glm::abs(b) + glm::abs(t) + double(radius));
      const dvec3 nd = rt::cylinderNormal<double>(pd, b, t, double(radius), part);
      const vec3 n(nd);
      vec3 wr(uniform(rng), uniform(rng), uniform(rng));
      if (glm::length(wr) < 1e-3f) continue;
      wr = glm::normalize(wr);
      const vec3 o = rt::offsetRayOrigin(p, pError, n, wr);
      const auto again = rt::intersectCylinder<float>(o, wr, base, top, radius, caps, 0.0f, kInf);
      const float cosine = glm::dot(wr, n);
      if (cosine > 0.0f) {
        ++tally.outward;
        tally.reHits += again.count;
        continue;
      }
      if (cosine >= -0.01f) continue;
      const double band = 4.0 * double(norm1(pError)) + 1e-4 * (len + double(radius));
      const double s = glm::dot(pd - b, w);
      const double rho = glm::length((pd - b) - s * w);
      if (part == rt::kCylinderSide ? (s < band || s > len - band) : rho > double(radius) - band)
        continue;
      int expected = 1;
      if (!caps) {
        // The open tube is left through its wall or through an open end: ask the reference
        // where the infinite cylinder is left, and skip exits within the band of an end.
        const dvec3 od = widen(o), wd = widen(wr);
        const dvec3 ld = wd - glm::dot(wd, w) * w, lo = (od - b) - glm::dot(od - b, w) * w;
        const double A = glm::dot(ld, ld), B = 2 * glm::dot(lo, ld),
                     C = glm::dot(lo, lo) - double(radius) * radius;
        const double tExit = (-B + std::sqrt(std::max(0.0, B * B - 4 * A * C))) / (2 * A);
        const double zExit = glm::dot(od + tExit * wd - b, w);
        if (std::abs(zExit) < band || std::abs(zExit - len) < band) continue;
        expected = (zExit > 0 && zExit < len) ? 1 : 0;
        sideExits += expected;
        openEnds += 1 - expected;
      }
      ++tally.inward;
      if (again.count != expected) ++tally.missedExits;
    }
    expectClean(tally);
    if (!caps) {
      EXPECT_GT(sideExits, 1000);
      EXPECT_GT(openEnds, 500);
    }
  }
}

TEST_P(SpawnedRays, NeverReHitTheirBox) {
  const float shift = GetParam();
  const vec3 at(shift, shift * 0.5f, -shift);
  const vec3 mn = at + vec3(-0.9f, -0.5f, -0.7f), mx = at + vec3(0.8f, 0.6f, 0.9f);
  const dvec3 a = widen(mn), c = widen(mx);
  const vec3 centre = 0.5f * (mn + mx);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  SpawnTally tally;
  for (int i = 0; i < 40000; ++i) {
    vec3 dir(uniform(rng), uniform(rng), uniform(rng));
    if (glm::length(dir) < 1e-3f) continue;
    const vec3 origin = centre + 4.0f * glm::normalize(dir);
    const vec3 target = centre + 0.8f * vec3(uniform(rng), uniform(rng), uniform(rng));
    const vec3 d = glm::normalize(target - origin);
    const auto first = rt::intersectBox<float>(origin, d, mn, mx, 0.0f, kInf);
    if (first.count == 0) continue;
    const uint8_t face = first.face[0];
    dvec3 pd = widen(origin) + double(first.t[0]) * widen(d);
    pd = rt::projectOntoBox<double>(pd, a, c, face);
    const vec3 p(pd);
    const vec3 pError = roundingError(pd, glm::abs(a) + glm::abs(c));
    const vec3 n = rt::boxNormal<float>(face);
    vec3 wr(uniform(rng), uniform(rng), uniform(rng));
    if (glm::length(wr) < 1e-3f) continue;
    wr = glm::normalize(wr);
    const vec3 o = rt::offsetRayOrigin(p, pError, n, wr);
    const auto again = rt::intersectBox<float>(o, wr, mn, mx, 0.0f, kInf);
    const float cosine = glm::dot(wr, n);
    if (cosine > 0.0f) {
      ++tally.outward;
      tally.reHits += again.count;
      continue;
    }
    if (cosine >= -0.01f) continue;
    const float band = 4.0f * norm1(pError);
    bool nearEdge = false;
    for (int j = 0; j < 3; ++j)
      if (j != face / 2 && (p[j] - mn[j] < band || mx[j] - p[j] < band)) nearEdge = true;
    if (nearEdge) continue;
    ++tally.inward;
    if (again.count != 1) ++tally.missedExits;
  }
  expectClean(tally);
}

INSTANTIATE_TEST_SUITE_P(Offsets, SpawnedRays, ::testing::Values(0.0f, 1e2f, 1e4f, 1e5f));

// ---------------------------------------------------------------------------------------------
// Cylinder, nearly parallel to the axis and strongly non-uniform directions
// ---------------------------------------------------------------------------------------------

namespace {

using LDvec = glm::vec<3, long double>;

template <class T>
[[gnu::noinline]] LDvec widenL(const glm::vec<3, T>& v) {
  return LDvec(static_cast<long double>(v.x), static_cast<long double>(v.y),
               static_cast<long double>(v.z));
}

// A random unit vector perpendicular to the unit vector w.
dvec3 randomPerpendicular(std::mt19937_64& rng, const dvec3& w) {
  std::normal_distribution<double> normal;
  for (;;) {
    const dvec3 v(normal(rng), normal(rng), normal(rng));
    const dvec3 p = v - glm::dot(v, w) * w;
    const double len = glm::length(p);
    if (len > 1e-3) return p / len;
  }
}

}  // namespace

// Rays from outside the top cap toward the base, tilted 1e-4, 1e-5 or 1e-6 rad from the axis and
// aimed within 0.9 r of it, pass through both caps: near the side quadratic's "parallel to the
// axis" threshold (|d⊥| ≈ 1e-5·|d| in float) its roots are too ill-conditioned to decide, and that
// must leave the caps to decide rather than drop the hit.
TYPED_TEST(CylinderTest, NearlyAxialRaysHitBothCaps) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  const T radius = T(0.5);
  const double length = 3.0;
  const dvec3 offset(0.3, 0.2, -0.1);
  const long double tol = std::is_same_v<T, float> ? 2e-5L : 1e-12L;
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> normal;
  for (bool oblique : {false, true}) {
    for (double tilt : {1e-4, 1e-5, 1e-6}) {
      int failures = 0;
      const int rays = 2000;
      for (int i = 0; i < rays; ++i) {
        dvec3 w(0, 0, 1);
        if (oblique) {
          dvec3 v;
          do v = dvec3(normal(rng), normal(rng), normal(rng));
          while (glm::length(v) < 1e-3);
          w = glm::normalize(v);
        }
        const V base(offset), top(offset + length * w);
        const dvec3 wf = glm::normalize(widen(top) - widen(base));  // the axis the routine sees
        const dvec3 d = glm::normalize(-wf + tilt * randomPerpendicular(rng, wf));
        // Aim at a point of the top cap within 0.85 r of the axis (the tilt moves the ray by at
        // most 5·tilt between the origin and the base), from 2 units above it.
        const double h = 0.85 * double(radius) * std::sqrt(uniform(rng));
        const dvec3 aim = widen(top) + h * randomPerpendicular(rng, wf);
        const V o(aim - 2.0 * d / -glm::dot(d, wf)), dT(d);
        // Expected cap hits, in long double on the T inputs.
        const LDvec oL = widenL(o), dL = widenL(dT), baseL = widenL(base), topL = widenL(top);
        const LDvec axisL = topL - baseL;
        const LDvec wL = axisL / std::sqrt(glm::dot(axisL, axisL));
        const long double da = glm::dot(dL, wL);
        const long double tTop = -glm::dot(oL - topL, wL) / da,
                          tBase = -glm::dot(oL - baseL, wL) / da;
        const auto r = rt::intersectCylinder<T>(o, dT, base, top, radius, true, T(0), kInfT<T>);
        const bool ok = r.count == 2 && r.part[0] == rt::kCylinderTopCap &&
                        r.part[1] == rt::kCylinderBaseCap &&
                        std::abs(static_cast<long double>(r.t[0]) - tTop) <= tol * tTop &&
                        std::abs(static_cast<long double>(r.t[1]) - tBase) <= tol * tBase;
        if (!ok) ++failures;
      }
      EXPECT_EQ(failures, 0) << (oblique ? "oblique axis" : "z axis") << ", tilt " << tilt << ": "
                             << failures << " of " << rays << " rays lost a cap hit";
    }
  }
}

// The object-space ray of a shape scaled by [1e-5, 1, 1] has a direction whose x component is
// 1e5 times the world one: its axial component is small next to the whole direction's norm, yet
// far above its own rounding error. The ray crosses the top cap and must hit it.
TYPED_TEST(CylinderTest, NonUniformlyScaledDirectionHitsTheCap) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  // World direction (0.98, 0, −0.2): in object space (98000, 0, −0.2), |d·ŵ| = 0.2 while
  // γ₁₀·‖d‖₁ ≈ 0.058 in float. From z = 2.5 it reaches the top plane z = 2 at t = 2.5.
  const V d(T(0.98) / T(1e-5), T(0), T(-0.2));
  const V o(T(-0.3) - T(2.5) * d.x, T(0.2), T(2.5));
  const auto r = zCylinder<T>(o, d, true);
  // Expected, in long double on the T inputs.
  const LDvec oL = widenL(o), dL = widenL(d);
  const long double tTop = (2.0L - oL.z) / dL.z;
  const long double xAtCap = oL.x + tTop * dL.x, yAtCap = oL.y + tTop * dL.y;
  ASSERT_LT(xAtCap * xAtCap + yAtCap * yAtCap, 0.81L);  // well inside the rim
  ASSERT_GE(r.count, 1);
  EXPECT_EQ(r.part[0], rt::kCylinderTopCap);
  const long double tol = std::is_same_v<T, float> ? 1e-5L : 1e-12L;
  EXPECT_NEAR(static_cast<long double>(r.t[0]), tTop, tol * tTop);
  // It leaves through the side, moving +x at 98000 per unit t.
  ASSERT_EQ(r.count, 2);
  EXPECT_EQ(r.part[1], rt::kCylinderSide);
  EXPECT_GT(r.t[1], r.t[0]);
  // Through the open tube it meets only the side's exit.
  const auto open = zCylinder<T>(o, d, false);
  ASSERT_EQ(open.count, 1);
  EXPECT_EQ(open.part[0], rt::kCylinderSide);
}
