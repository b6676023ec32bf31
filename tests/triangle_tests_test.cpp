// Ray/triangle tests: hand-computed hits and misses for every method in float and double,
// agreement with a long-double Cramer's-rule reference on random interior hits, rays through the
// shared edge of two triangles (which only the watertight test is sure to catch), and the names.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <tuple>

#include <gtest/gtest.h>

#include "triangle_tests.h"

using glm::dvec3;
using glm::vec3;

namespace {

template <class T>
constexpr T kInfT = std::numeric_limits<T>::infinity();

// The exact double value of a vector of T. GCC 12 at -O2 and above can drop the rounding from a
// double → float → double round trip it vectorises, which would hand the reference other values
// than the method under test saw: widening in a function that is never inlined keeps them.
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
rt::TriangleHit<T> hit(rt::TriangleTest method, const glm::vec<3, T>& o, const glm::vec<3, T>& d,
                       const glm::vec<3, T>& a, const glm::vec<3, T>& b, const glm::vec<3, T>& c,
                       T tMin = T(0), T tMax = kInfT<T>) {
  return rt::intersectTriangle<T>(method, o, d, a, b, c, tMin, tMax);
}

template <class T>
class TriangleTestsTest : public ::testing::Test {};
using Precisions = ::testing::Types<float, double>;
TYPED_TEST_SUITE(TriangleTestsTest, Precisions);

// The triangle A = (1, 1, −2), B = (5, 1, −2), C = (1, 5, −2) in the plane z = −2, where the point
// (x, y, −2) has u = (x − 1)/4, v = (y − 1)/4: small integers, so every method is exact on it.
template <class T>
struct Flat {
  glm::vec<3, T> a{1, 1, -2}, b{5, 1, -2}, c{1, 5, -2};
};

// The triangle A = (1, 0, 0), B = (0, 2, 0), C = (0, 0, 3), N = (B − A) × (C − A) = (6, 3, 2). The
// point with u = 0.2, v = 0.3 is 0.5·A + 0.2·B + 0.3·C = (0.5, 0.4, 0.9); the ray with
// d = (−1, −0.5, −2) from Q − 2d = (2.5, 1.4, 4.9) meets it at t = 2 (N·d = −11.5, not grazing).
template <class T>
struct Oblique {
  glm::vec<3, T> a{1, 0, 0}, b{0, 2, 0}, c{0, 0, 3};
  glm::vec<3, T> q{T(0.5), T(0.4), T(0.9)}, d{-1, T(-0.5), -2};
};

// Inputs rounded to float move the oblique hit by about an ULP of the coordinates.
template <class T>
T obliqueTolerance() {
  return std::is_same_v<T, float> ? T(1e-5) : T(1e-12);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Hand-computed hits and misses, every method

TYPED_TEST(TriangleTestsTest, AxisAlignedInteriorHit) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  const Flat<T> f;
  for (rt::TriangleTest m : rt::kTriangleTests) {
    SCOPED_TRACE(rt::triangleTestName(m));
    // Down onto (2, 3, −2): t = 5, u = 1/4, v = 1/2.
    auto h = hit<T>(m, V(2, 3, 3), V(0, 0, -1), f.a, f.b, f.c);
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, T(5), ulps<T>(5));
    EXPECT_NEAR(h.u, T(0.25), ulps<T>(1));
    EXPECT_NEAR(h.v, T(0.5), ulps<T>(1));
    // A direction of length 2 halves t.
    h = hit<T>(m, V(2, 3, 3), V(0, 0, -2), f.a, f.b, f.c);
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, T(2.5), ulps<T>(3));
    // From the other side (two-sided).
    h = hit<T>(m, V(2, 3, -7), V(0, 0, 1), f.a, f.b, f.c);
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, T(5), ulps<T>(5));
    EXPECT_NEAR(h.u, T(0.25), ulps<T>(1));
    EXPECT_NEAR(h.v, T(0.5), ulps<T>(1));
    // The other winding (A, C, B): same hit, the weights of B and C trade places.
    h = hit<T>(m, V(2, 3, 3), V(0, 0, -1), f.a, f.c, f.b);
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, T(5), ulps<T>(5));
    EXPECT_NEAR(h.u, T(0.5), ulps<T>(1));
    EXPECT_NEAR(h.v, T(0.25), ulps<T>(1));
    // Oblique ray onto the same point: from (4, 1, 1) along (−2, 2, −3), t = 1.
    h = hit<T>(m, V(4, 1, 1), V(-2, 2, -3), f.a, f.b, f.c);
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, T(1), ulps<T>(1));
    EXPECT_NEAR(h.u, T(0.25), ulps<T>(1));
    EXPECT_NEAR(h.v, T(0.5), ulps<T>(1));
  }
}

TYPED_TEST(TriangleTestsTest, ObliqueInteriorHit) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  const Oblique<T> g;
  const T tol = obliqueTolerance<T>();
  for (rt::TriangleTest m : rt::kTriangleTests) {
    SCOPED_TRACE(rt::triangleTestName(m));
    const V o = g.q - T(2) * g.d;
    auto h = hit<T>(m, o, g.d, g.a, g.b, g.c);
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, T(2), tol);
    EXPECT_NEAR(h.u, T(0.2), tol);
    EXPECT_NEAR(h.v, T(0.3), tol);
    // From the far side, and with the other winding.
    h = hit<T>(m, g.q + T(2) * g.d, -g.d, g.a, g.b, g.c);
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, T(2), tol);
    EXPECT_NEAR(h.u, T(0.2), tol);
    EXPECT_NEAR(h.v, T(0.3), tol);
    h = hit<T>(m, o, g.d, g.a, g.c, g.b);
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.u, T(0.3), tol);
    EXPECT_NEAR(h.v, T(0.2), tol);
    // Vertices rotated to (B, C, A): the point is 0.2·B + 0.3·C + 0.5·A, so u = 0.3 (C), v = 0.5
    // (A).
    h = hit<T>(m, o, g.d, g.b, g.c, g.a);
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, T(2), tol);
    EXPECT_NEAR(h.u, T(0.3), tol);
    EXPECT_NEAR(h.v, T(0.5), tol);
  }
}

TYPED_TEST(TriangleTestsTest, Misses) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  const Oblique<T> g;
  const Flat<T> f;
  // Points of the oblique triangle's plane outside it: u + v > 1, u < 0, v < 0.
  const auto planePoint = [&](T u, T v) { return (T(1) - u - v) * g.a + u * g.b + v * g.c; };
  for (rt::TriangleTest m : rt::kTriangleTests) {
    SCOPED_TRACE(rt::triangleTestName(m));
    for (const V p : {planePoint(T(0.7), T(0.6)), planePoint(T(-0.2), T(0.5)),
                      planePoint(T(0.4), T(-0.1)), planePoint(T(2), T(2))}) {
      EXPECT_FALSE(hit<T>(m, p - T(2) * g.d, g.d, g.a, g.b, g.c).hit);
      EXPECT_FALSE(hit<T>(m, p + T(2) * g.d, -g.d, g.a, g.b, g.c).hit);
    }
    // Behind the origin: the plane is crossed at t = −2.
    EXPECT_FALSE(hit<T>(m, g.q + T(2) * g.d, g.d, g.a, g.b, g.c).hit);
    EXPECT_FALSE(hit<T>(m, V(2, 3, -7), V(0, 0, -1), f.a, f.b, f.c).hit);
    // Parallel to the plane, above it, and in it straight across the triangle's interior
    // (through (1, 2.5, −2) on AC at t = 1 and (2, 2.75, −2) inside at t = 1.5).
    EXPECT_FALSE(hit<T>(m, V(0, 0, 0), V(1, T(0.5), 0), f.a, f.b, f.c).hit);
    EXPECT_FALSE(hit<T>(m, V(-1, 2, -2), V(2, 1, 0), f.a, f.b, f.c).hit);
    // A degenerate triangle (collinear vertices), even for a ray through one of its points.
    EXPECT_FALSE(hit<T>(m, V(1, 1, 5), V(0, 0, -1), V(0, 0, 0), V(1, 1, 1), V(2, 2, 2)).hit);
    // The segment ends: the flat hit at t = 5 is outside (0, 4.5) and (5.5, ∞), inside (4.5, 5.5).
    EXPECT_FALSE(hit<T>(m, V(2, 3, 3), V(0, 0, -1), f.a, f.b, f.c, T(0), T(4.5)).hit);
    EXPECT_FALSE(hit<T>(m, V(2, 3, 3), V(0, 0, -1), f.a, f.b, f.c, T(5.5), kInfT<T>).hit);
    EXPECT_TRUE(hit<T>(m, V(2, 3, 3), V(0, 0, -1), f.a, f.b, f.c, T(4.5), T(5.5)).hit);
  }
}

// Just outside the flat triangle's edge AC (x = 1 − 4δ: u = −δ, v = 1/2): the exact methods miss,
// moller-trumbore-eps accepts δ < 1e-5 and the barycentric method δ ≤ tolerance/2, as stated in
// their comments; the barycentric method then reports u = +δ, the lengths having lost the sign.
TYPED_TEST(TriangleTestsTest, PaddedMethodsAcceptPointsJustOutside) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  using rt::TriangleTest;
  const Flat<T> f;
  const auto justOutside = [&](TriangleTest m, T delta) {
    return hit<T>(m, V(T(1) - T(4) * delta, 3, 3), V(0, 0, -1), f.a, f.b, f.c);
  };
  const T bandIn = rt::kBarycentricSumTolerance<T> / T(5),
          bandOut = rt::kBarycentricSumTolerance<T> * T(5);
  for (T delta : {T(2e-6), bandIn}) {
    SCOPED_TRACE(delta);
    for (TriangleTest m : {TriangleTest::InsideOutside, TriangleTest::Projection,
                           TriangleTest::MollerTrumbore, TriangleTest::Watertight})
      EXPECT_FALSE(justOutside(m, delta).hit) << rt::triangleTestName(m);
  }
  const auto eps = justOutside(TriangleTest::MollerTrumboreEps, T(2e-6));
  ASSERT_TRUE(eps.hit);
  EXPECT_NEAR(eps.u, T(-2e-6), T(1e-7));
  EXPECT_FALSE(justOutside(TriangleTest::MollerTrumboreEps, T(2e-5)).hit);
  const auto bary = justOutside(TriangleTest::Barycentric, bandIn);
  ASSERT_TRUE(bary.hit);
  EXPECT_NEAR(bary.u, bandIn, bandIn * T(0.05));
  EXPECT_NEAR(bary.v, T(0.5), ulps<T>(1, 16));
  EXPECT_FALSE(justOutside(TriangleTest::Barycentric, bandOut).hit);
}

// The dispatcher must run the method it is named for: on random rays the methods' roundings differ,
// so a swapped case would show up as a different bit somewhere.
TYPED_TEST(TriangleTestsTest, DispatchRunsTheNamedMethod) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  std::mt19937 rng(5);
  std::uniform_real_distribution<T> uniform(T(-1), T(1));
  for (int i = 0; i < 1000; ++i) {
    const V a(uniform(rng), uniform(rng), uniform(rng)),
        b(uniform(rng), uniform(rng), uniform(rng)), c(uniform(rng), uniform(rng), uniform(rng));
    const V o = T(3) * V(uniform(rng), uniform(rng), uniform(rng));
    const V d = (a + b + c) / T(3) + T(0.5) * V(uniform(rng), uniform(rng), uniform(rng)) - o;
    const rt::TriangleHit<T> direct[] = {
        rt::intersectInsideOutside<T>(o, d, a, b, c, T(0), kInfT<T>),
        rt::intersectBarycentric<T>(o, d, a, b, c, T(0), kInfT<T>),
        rt::intersectProjection<T>(o, d, a, b, c, T(0), kInfT<T>),
        rt::intersectMollerTrumbore<T>(o, d, a, b, c, T(0), kInfT<T>),
        rt::intersectMollerTrumboreEps<T>(o, d, a, b, c, T(0), kInfT<T>),
        rt::intersectWatertight<T>(o, d, a, b, c, T(0), kInfT<T>)};
    for (int k = 0; k < 6; ++k) {
      const auto h = hit<T>(rt::kTriangleTests[k], o, d, a, b, c);
      ASSERT_EQ(h.hit, direct[k].hit)
          << rt::triangleTestName(rt::kTriangleTests[k]) << " ray " << i;
      ASSERT_EQ(h.t, direct[k].t);
      ASSERT_EQ(h.u, direct[k].u);
      ASSERT_EQ(h.v, direct[k].v);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Agreement on random interior hits

namespace {

struct InteriorRay {
  dvec3 a, b, c, o, d;
};

// Twice the triangle's area over its longest edge: the smallest height.
double smallestHeight(const dvec3& a, const dvec3& b, const dvec3& c) {
  const double longest = std::max({glm::length(b - a), glm::length(c - b), glm::length(a - c)});
  return glm::length(glm::cross(b - a, c - a)) / longest;
}

double smallestAngleDegrees(const dvec3& a, const dvec3& b, const dvec3& c) {
  const auto angle = [](const dvec3& p, const dvec3& q, const dvec3& r) {
    return std::acos(std::clamp(glm::dot(glm::normalize(q - p), glm::normalize(r - p)), -1.0, 1.0));
  };
  return std::min({angle(a, b, c), angle(b, c, a), angle(c, a, b)}) * 180.0 / 3.141592653589793;
}

// A well-shaped triangle (every angle ≥ 20°, smallest height ≥ size/4) of size 0.5 … 1 near the
// origin, and a ray at least 30° off its plane, from 0.5 … 2 sizes away, aimed at an interior
// point whose barycentrics are all ≥ 0.01.
InteriorRay randomInteriorRay(std::mt19937& rng) {
  std::uniform_real_distribution<double> sym(-1.0, 1.0), unit(0.0, 1.0);
  const auto vec = [&] { return dvec3(sym(rng), sym(rng), sym(rng)); };
  for (;;) {
    const dvec3 centre = vec();
    const double size = 0.5 + 0.5 * unit(rng);
    const dvec3 a = centre + size * vec(), b = centre + size * vec(), c = centre + size * vec();
    if (smallestAngleDegrees(a, b, c) < 20.0 || smallestHeight(a, b, c) < 0.25 * size) continue;
    double beta = unit(rng), gamma = unit(rng);
    if (beta + gamma > 1.0) beta = 1.0 - beta, gamma = 1.0 - gamma;
    const double alpha = 1.0 - beta - gamma;
    if (std::min({alpha, beta, gamma}) < 0.01) continue;
    const dvec3 target = alpha * a + beta * b + gamma * c;
    const dvec3 w = vec();
    if (glm::length(w) < 0.1) continue;
    const dvec3 dir = glm::normalize(w);
    if (std::abs(glm::dot(dir, glm::normalize(glm::cross(b - a, c - a)))) < 0.5) continue;
    const double distance = size * (0.5 + 1.5 * unit(rng));
    const double speed = 0.5 + 1.5 * unit(rng);  // |d| ≠ 1: t = distance / speed
    return {a, b, c, target - distance * dir, speed * dir};
  }
}

// The exact hit of o + t·d with a + u·(b − a) + v·(c − a), by Cramer's rule on that 3×3 system in
// long double (x87 extended, 64-bit significand): none of the methods under test, and 11 bits
// finer than double. Its own error is a few 2^-64 relative for these well-shaped triangles.
struct ExactHit {
  long double t, u, v;
};

ExactHit cramer(const dvec3& o, const dvec3& d, const dvec3& a, const dvec3& b, const dvec3& c) {
  using L = long double;
  const auto sub = [](const dvec3& p, const dvec3& q) {
    return std::array<L, 3>{L(p.x) - L(q.x), L(p.y) - L(q.y), L(p.z) - L(q.z)};
  };
  const std::array<L, 3> e1 = sub(b, a), e2 = sub(c, a), s = sub(o, a),
                         md = {-L(d.x), -L(d.y), -L(d.z)};
  // Columns (e1, e2, −d) times (u, v, t) equal s = o − a.
  const auto det = [](const std::array<L, 3>& x, const std::array<L, 3>& y,
                      const std::array<L, 3>& z) {
    return x[0] * (y[1] * z[2] - y[2] * z[1]) - y[0] * (x[1] * z[2] - x[2] * z[1]) +
           z[0] * (x[1] * y[2] - x[2] * y[1]);
  };
  const L D = det(e1, e2, md);
  return {det(e1, e2, s) / D, det(s, e2, md) / D, det(e1, s, md) / D};
}

}  // namespace

// Tolerances, fixed before measuring: float |Δt|/t ≤ 1e-4, |Δu|, |Δv| ≤ 1e-4; double 1e-10. Why:
// each method computes the hit from a handful of roundings of coordinates of magnitude R, so its
// point moves within the plane by about 5·u·R / cos θ (u the unit roundoff, θ the ray's angle from
// the normal), and its barycentrics by that over the smallest height h. Here R/h ≤ 29 and
// 1/cos θ ≤ 2, about 1.7e-5 in float and 3e-14 in double at worst, and t is no worse conditioned
// (the origin is at least half a size away): the tolerances leave a margin of 6 in float and
// 3000 in double. The reference is Cramer's rule in long double on exactly the values the method
// saw, so the double watertight test is checked too rather than compared with itself.
TYPED_TEST(TriangleTestsTest, AllMethodsAgreeOnInteriorHits) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  const double tol = std::is_same_v<T, float> ? 1e-4 : 1e-10;
  constexpr int kRays = 20000;
  std::mt19937 rng(23);
  double worstT[6] = {}, worstU[6] = {}, worstV[6] = {};
  int misses[6] = {};
  for (int i = 0; i < kRays; ++i) {
    const InteriorRay r = randomInteriorRay(rng);
    const V a(r.a), b(r.b), c(r.c), o(r.o), d(r.d);
    const ExactHit ref = cramer(widen(o), widen(d), widen(a), widen(b), widen(c));
    ASSERT_GT(ref.t, 0.0L) << "ray " << i;
    // the float rounding kept it inside
    ASSERT_GT(std::min({ref.u, ref.v, 1.0L - ref.u - ref.v}), 0.0L) << "ray " << i;
    for (int k = 0; k < 6; ++k) {
      const auto h = hit<T>(rt::kTriangleTests[k], o, d, a, b, c);
      if (!h.hit) {
        ++misses[k];
        continue;
      }
      worstT[k] = std::max(worstT[k], double(std::abs((long double)h.t - ref.t) / ref.t));
      worstU[k] = std::max(worstU[k], double(std::abs((long double)h.u - ref.u)));
      worstV[k] = std::max(worstV[k], double(std::abs((long double)h.v - ref.v)));
    }
  }
  for (int k = 0; k < 6; ++k) {
    const char* name = rt::triangleTestName(rt::kTriangleTests[k]);
    std::printf("%s %-19s %d rays: worst |dt|/t %.3g, |du| %.3g, |dv| %.3g, misses %d\n",
                std::is_same_v<T, float> ? "float " : "double", name, kRays, worstT[k], worstU[k],
                worstV[k], misses[k]);
    EXPECT_EQ(misses[k], 0) << name;
    EXPECT_LE(worstT[k], tol) << name;
    EXPECT_LE(worstU[k], tol) << name;
    EXPECT_LE(worstV[k], tol) << name;
  }
}

// ---------------------------------------------------------------------------------------------
// Watertightness: rays exactly through the edge two triangles share

namespace {

// Vertices on a grid of 2^-8 in [−4, 4]³ and edge parameters s = k/1024: A + s·(C − A) then needs
// at most 22 significant bits, so the point on the edge is a float exactly; origins on the same
// grid in [−16, 16]³ make d = P − o exact too, so each ray passes exactly through its point.
struct EdgeRay {
  vec3 a, b, c, d2;  // triangles (a, b, c) and (a, c, d2) share the edge a–c
  vec3 o, d;
};

double onGrid(std::mt19937& rng, double half) {
  std::uniform_int_distribution<int> k(-int(half * 256), int(half * 256));
  return k(rng) / 256.0;
}

EdgeRay randomEdgeRay(std::mt19937& rng) {
  std::uniform_int_distribution<int> edgeK(103, 921);  // s in [0.1, 0.9]
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto point = [&](double half) {
    return dvec3(onGrid(rng, half), onGrid(rng, half), onGrid(rng, half));
  };
  const auto snap = [](const dvec3& p) { return glm::round(p * 256.0) / 256.0; };
  for (;;) {
    const dvec3 a = point(4), c = point(4), e = c - a;
    if (glm::length(e) < 1.0) continue;
    const dvec3 w = point(2);
    // w well off the edge's line
    if (glm::length(glm::cross(e, w)) < 0.5 * glm::length(e)) continue;
    // B and D on opposite sides of the edge, a little off one plane (a folded quad).
    const dvec3 b = snap(a + (0.2 + 0.6 * unit(rng)) * e + w + point(0.25));
    const dvec3 d2 = snap(a + (0.2 + 0.6 * unit(rng)) * e - w + point(0.25));
    if (!(glm::dot(glm::cross(e, b - a), glm::cross(e, d2 - a)) < 0.0)) continue;
    const dvec3 p = a + (edgeK(rng) / 1024.0) * e;
    const dvec3 o = point(16);
    if (glm::length(p - o) < 1.0) continue;
    // Seen along the ray, B and D must lie on opposite sides of the edge, clear of grazing either
    // triangle: a folded quad seen edge-on has a silhouette there, which a ray may rightly pass.
    const dvec3 dir = glm::normalize(p - o);
    const double sideB = glm::dot(dir, glm::normalize(glm::cross(e, b - a)));
    const double sideD = glm::dot(dir, glm::normalize(glm::cross(e, d2 - a)));
    if (!(sideB * sideD < 0.0) || std::min(std::abs(sideB), std::abs(sideD)) < 0.01) continue;
    return {vec3(a), vec3(b), vec3(c), vec3(d2), vec3(o), vec3(p - o)};
  }
}

}  // namespace

// Every ray passes through the interior of the edge a quad's two triangles share, so it must hit
// at least one: the watertight test (float and double) lets none through. Every method's leaks
// and double hits are printed; Möller–Trumbore must leak on some rays and moller-trumbore-eps
// must hit both triangles on some.
TEST(Watertightness, RaysThroughASharedEdgeHitAtLeastOneTriangle) {
  constexpr int kRays = 200000;
  std::mt19937 rng(31);
  int leaks[6] = {}, both[6] = {}, doubleLeaks = 0, notExact = 0;
  for (int i = 0; i < kRays; ++i) {
    const EdgeRay r = randomEdgeRay(rng);
    // The construction's promise, checked in double, where these products are exact: o + d is
    // the point, which lies on the line through a and c.
    const dvec3 pa = widen(r.o) + widen(r.d) - widen(r.a), ca = widen(r.c) - widen(r.a);
    if (glm::cross(pa, ca) != dvec3(0)) ++notExact;
    // Vertex order varies (rotations, the second triangle's winding flipped) so every edge
    // function takes its turn at the shared edge.
    const vec3 t1[3] = {r.a, r.b, r.c};
    const vec3 t2[3] = {r.a, r.c, r.d2};
    const int rot1 = i % 3, rot2 = (i / 3) % 3;
    const bool flip = (i / 9) % 2 == 1;
    const vec3 &a1 = t1[rot1], &b1 = t1[(rot1 + 1) % 3], &c1 = t1[(rot1 + 2) % 3];
    const vec3 &a2 = t2[rot2], &b2 = t2[(rot2 + (flip ? 2 : 1)) % 3],
               &c2 = t2[(rot2 + (flip ? 1 : 2)) % 3];
    for (int k = 0; k < 6; ++k) {
      const bool h1 = hit<float>(rt::kTriangleTests[k], r.o, r.d, a1, b1, c1).hit;
      const bool h2 = hit<float>(rt::kTriangleTests[k], r.o, r.d, a2, b2, c2).hit;
      leaks[k] += !h1 && !h2;
      both[k] += h1 && h2;
    }
    const auto wide = [](const vec3& v) { return widen(v); };
    const bool w1 = rt::intersectWatertight<double>(wide(r.o), wide(r.d), wide(a1), wide(b1),
                                                    wide(c1), 0.0, kInfT<double>)
                        .hit;
    const bool w2 = rt::intersectWatertight<double>(wide(r.o), wide(r.d), wide(a2), wide(b2),
                                                    wide(c2), 0.0, kInfT<double>)
                        .hit;
    doubleLeaks += !w1 && !w2;
  }
  for (int k = 0; k < 6; ++k)
    std::printf("float %-19s %d rays through a shared edge: %d hit neither triangle, %d hit both\n",
                rt::triangleTestName(rt::kTriangleTests[k]), kRays, leaks[k], both[k]);
  std::printf("double watertight: %d hit neither triangle\n", doubleLeaks);
  ASSERT_EQ(notExact, 0);
  const auto index = [](rt::TriangleTest m) {
    return int(std::find(std::begin(rt::kTriangleTests), std::end(rt::kTriangleTests), m) -
               std::begin(rt::kTriangleTests));
  };
  EXPECT_EQ(leaks[index(rt::TriangleTest::Watertight)], 0);
  EXPECT_EQ(doubleLeaks, 0);
  EXPECT_GT(both[index(rt::TriangleTest::MollerTrumboreEps)], 0);
  // Möller–Trumbore leaks on several percent of these rays with this seed (deterministic).
  EXPECT_GT(leaks[index(rt::TriangleTest::MollerTrumbore)], 0);
}

// ---------------------------------------------------------------------------------------------
// Names

TEST(TriangleTestNames, RoundTripAndRejectOthers) {
  const char* expected[] = {"inside-outside",  "barycentric",         "projection",
                            "moller-trumbore", "moller-trumbore-eps", "watertight"};
  for (int k = 0; k < 6; ++k) {
    const rt::TriangleTest m = rt::kTriangleTests[k];
    EXPECT_STREQ(rt::triangleTestName(m), expected[k]);
    const auto parsed = rt::triangleTestFromName(expected[k]);
    ASSERT_TRUE(parsed.has_value()) << expected[k];
    EXPECT_EQ(*parsed, m);
  }
  for (const char* other : {"", "Watertight", "moller", "moller_trumbore", "watertight ",
                            " barycentric", "moller-trumbore-epsilon", "inside", "möller-trumbore"})
    EXPECT_FALSE(rt::triangleTestFromName(other).has_value()) << '"' << other << '"';
}

// A ray leaving a point exactly on a triangle's plane (a zero offset, where the point is exact:
// the plane y = 0, a tilted rising direction) computes t ≈ 0 of either sign from the shear's
// rounding; the watertight test must not report it. Seen as shadow acne in a naive render of
// the TwoSidedPlane sample before the t bound.
TEST(Watertight, RayFromAPointOnThePlaneDoesNotHitIt) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<float> coordinate(-0.9f, 0.9f), slope(-3.0f, 3.0f);
  const vec3 a(-1, 0, -1), b(1, 0, -1), c(-1, 0, 1), e(1, 0, 1);
  int selfHits = 0;  // without the bound: 8,802 of these 80,000 queries hit
  for (int i = 0; i < 20000; ++i) {
    const vec3 o(coordinate(rng), 0.0f, coordinate(rng));
    const vec3 d(slope(rng), 0.2f + std::abs(slope(rng)), slope(rng));
    for (const auto& [p, q, r] : {std::tuple{a, c, b}, std::tuple{b, c, e}}) {
      selfHits +=
          rt::intersectTriangle<float>(rt::TriangleTest::Watertight, o, d, p, q, r, 0.0f, 1e30f)
              .hit;
      selfHits += rt::intersectTriangle<double>(rt::TriangleTest::Watertight, dvec3(o), dvec3(d),
                                                dvec3(p), dvec3(q), dvec3(r), 0.0, 1e30)
                      .hit;
    }
  }
  EXPECT_EQ(selfHits, 0);
}
