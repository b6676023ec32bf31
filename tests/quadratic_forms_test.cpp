// The two ways of solving the sphere's and the cylinder side's quadratic: the cancellation-free
// form (the default) and the textbook (−b ∓ √(b² − 4ac))/2a. Both against closed-form hits on easy
// rays; the textbook form's known failure on quadrics far from the ray's origin, measured against
// a long-double reference; both error bounds honest for origins on the surface; and the default
// (stable) results pinned to the bits they had before the textbook form existed.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "cylinder_intersect.h"
#include "quadratic_form.h"
#include "sphere_intersect.h"

using glm::dvec3;
using glm::vec3;
using rt::QuadraticForm;

namespace {

template <class T>
constexpr T kInfT = std::numeric_limits<T>::infinity();

constexpr QuadraticForm kForms[] = {QuadraticForm::Stable, QuadraticForm::Naive};

const char* name(QuadraticForm form) { return form == QuadraticForm::Stable ? "stable" : "naive"; }

// The exact double value of a vector or scalar of T. GCC 12 at -O2 and above can drop the
// rounding from a double → float → double round trip it vectorises; widening in a function that
// is never inlined keeps the values the routine under test saw.
template <class T>
[[gnu::noinline]] dvec3 widen(const glm::vec<3, T>& v) {
  return dvec3(v);
}
template <class T>
[[gnu::noinline]] double widen(T v) {
  return double(v);
}

// A tolerance of `count` machine epsilons at the given magnitude.
template <class T>
T ulps(T magnitude, T count = 8) {
  return count * std::numeric_limits<T>::epsilon() * magnitude;
}

template <class T>
class QuadraticFormsTest : public ::testing::Test {};
using Precisions = ::testing::Types<float, double>;
TYPED_TEST_SUITE(QuadraticFormsTest, Precisions);

// ---------------------------------------------------------------------------------------------
// Long-double references, from the exact values of the float or double inputs. Long double is
// x87 extended here (64-bit significand), 11 bits more than double and 40 more than float.

using LD = long double;
struct LVec {
  LD x, y, z;
};
LVec lvec(const dvec3& v) { return {LD(v.x), LD(v.y), LD(v.z)}; }
LVec operator-(const LVec& a, const LVec& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
LVec operator+(const LVec& a, const LVec& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
LVec operator*(LD s, const LVec& a) { return {s * a.x, s * a.y, s * a.z}; }
LD dot(const LVec& a, const LVec& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

// The near root of |f + t·d|² = r² with f, d perpendicular-projected already (or not, for the
// sphere), by the cancellation-free form in long double; NaN when the line misses.
LD referenceNearRoot(const LVec& f, const LVec& d, LD r) {
  const LD a = dot(d, d);
  const LD bHalf = dot(f, d);
  const LVec l = f - (bHalf / a) * d;
  const LD h = r * r - dot(l, l);
  if (!(h > 0)) return std::numeric_limits<LD>::quiet_NaN();
  const LD c = dot(f, f) - r * r;
  const LD q = -(bHalf + std::copysign(std::sqrt(a * h), bHalf));
  const LD t0 = c / q, t1 = q / a;
  return std::min(t0, t1);
}

LD referenceSphere(const dvec3& o, const dvec3& d, const dvec3& centre, double r) {
  return referenceNearRoot(lvec(o) - lvec(centre), lvec(d), LD(r));
}

// The infinite cylinder through base and top.
LD referenceCylinder(const dvec3& o, const dvec3& d, const dvec3& base, const dvec3& top,
                     double r) {
  const LVec axis = lvec(top) - lvec(base);
  const LVec w = (1 / std::sqrt(dot(axis, axis))) * axis;
  const LVec g = lvec(o) - lvec(base), dd = lvec(d);
  return referenceNearRoot(g - dot(g, w) * w, dd - dot(dd, w) * w, LD(r));
}

// ---------------------------------------------------------------------------------------------
// Relative errors of the near root over a set of rays, and their summary.

struct ErrorStats {
  double median = 0, max = 0;
  int misses = 0;  // rays the reference hits and the form reported nothing for
};

// Misses count as an infinite error: the hit is lost altogether.
ErrorStats summarise(std::vector<double> errors) {
  ErrorStats s;
  for (double& e : errors)
    if (std::isinf(e)) ++s.misses;
  std::sort(errors.begin(), errors.end());
  s.median = errors[errors.size() / 2];
  s.max = errors.back();
  return s;
}

struct DistanceRow {
  double ratio;  // distance / radius
  ErrorStats stable, naive;
};

void printTable(const char* title, double epsilon, const std::vector<DistanceRow>& rows) {
  std::printf("%s: relative error of the near root (in units of epsilon = %.3g)\n", title, epsilon);
  std::printf("  %9s | %12s %12s %6s | %12s %12s %6s\n", "D/r", "stable med", "stable max",
              "misses", "naive med", "naive max", "misses");
  for (const DistanceRow& r : rows)
    std::printf("  %9.3g | %12.3g %12.3g %6d | %12.3g %12.3g %6d\n", r.ratio,
                r.stable.median / epsilon, r.stable.max / epsilon, r.stable.misses,
                r.naive.median / epsilon, r.naive.max / epsilon, r.naive.misses);
}

// D/r from 1e1 to 1e6, four steps a decade.
std::vector<double> distanceRatios() {
  std::vector<double> ratios;
  for (int k = 4; k <= 24; ++k) ratios.push_back(std::pow(10.0, k / 4.0));
  return ratios;
}

// A random unit vector.
dvec3 randomDirection(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  for (;;) {
    const dvec3 v(normal(rng), normal(rng), normal(rng));
    const double len = glm::length(v);
    if (len > 1e-3) return v / len;
  }
}

// Two unit vectors completing the unit w to an orthonormal frame.
void frame(const dvec3& w, dvec3& u1, dvec3& u2) {
  u1 = glm::normalize(glm::cross(w, std::abs(w.x) < 0.6 ? dvec3(1, 0, 0) : dvec3(0, 1, 0)));
  u2 = glm::cross(w, u1);
}

constexpr int kOrigins = 64;       // per distance
constexpr int kRaysPerOrigin = 8;  // one at the centre (the axis), the rest at random points

// Near-root errors of both forms for spheres seen from distance ratio·radius: from kOrigins
// random directions, rays at the centre and at uniform random points of the disc of radius
// 0.9·r facing the origin (clear of grazing, where the root is ill-conditioned in any form).
template <class T>
DistanceRow sphereRow(double ratio, std::mt19937& rng) {
  using V = glm::vec<3, T>;
  const V centre(T(0.25), T(-0.5), T(0.125));
  const T radius = T(0.75);
  const dvec3 c = widen(centre);
  const double r = widen(radius);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<double> errors[2];
  for (int i = 0; i < kOrigins; ++i) {
    const dvec3 w = randomDirection(rng);
    dvec3 u1, u2;
    frame(w, u1, u2);
    const V o(c + ratio * r * w);
    for (int k = 0; k < kRaysPerOrigin; ++k) {
      const double rho = k == 0 ? 0.0 : 0.9 * r * std::sqrt(unit(rng));
      const double phi = 6.283185307179586 * unit(rng);
      const dvec3 target = c + rho * (std::cos(phi) * u1 + std::sin(phi) * u2);
      const V d(glm::normalize(target - widen(o)));
      const LD ref = referenceSphere(widen(o), widen(d), c, r);
      EXPECT_TRUE(ref > 0) << "the reference misses a ray aimed inside the disc";
      if (!(ref > 0)) continue;
      for (int f = 0; f < 2; ++f) {
        const auto h = rt::intersectSphere<T>(o, d, centre, radius, T(0), kInfT<T>, kForms[f]);
        errors[f].push_back(h.count == 0 ? kInfT<double>
                                         : double(std::abs(LD(h.t[0]) - ref) / ref));
      }
    }
  }
  return {ratio, summarise(errors[0]), summarise(errors[1])};
}

// The same for the side of an open tube seen from distance ratio·radius from its axis, level
// with its middle: rays at the axis's midpoint and at uniform random points of the rectangle
// facing the origin, within 0.9·r of the axis and 0.8 of the half-length of the middle.
template <class T>
DistanceRow cylinderRow(double ratio, std::mt19937& rng) {
  using V = glm::vec<3, T>;
  const V base(T(0.25), T(-0.5), T(0.125)), top = base + V(T(0.5), T(1.25), T(-0.75));
  const T radius = T(0.75);
  const dvec3 b = widen(base), tp = widen(top);
  const double r = widen(radius);
  const double len = glm::length(tp - b);
  const dvec3 w = (tp - b) / len, mid = 0.5 * (b + tp);
  dvec3 p1, p2;
  frame(w, p1, p2);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::vector<double> errors[2];
  for (int i = 0; i < kOrigins; ++i) {
    const double phi = 3.141592653589793 * uniform(rng);
    const dvec3 radial = std::cos(phi) * p1 + std::sin(phi) * p2;
    const dvec3 across = glm::cross(w, radial);
    const V o(mid + ratio * r * radial);
    for (int k = 0; k < kRaysPerOrigin; ++k) {
      const dvec3 target =
          k == 0 ? mid : mid + 0.9 * r * uniform(rng) * across + 0.4 * len * uniform(rng) * w;
      const V d(glm::normalize(target - widen(o)));
      const LD ref = referenceCylinder(widen(o), widen(d), b, tp, r);
      EXPECT_TRUE(ref > 0) << "the reference misses a ray aimed inside the silhouette";
      if (!(ref > 0)) continue;
      for (int f = 0; f < 2; ++f) {
        const auto h =
            rt::intersectCylinder<T>(o, d, base, top, radius, false, T(0), kInfT<T>, kForms[f]);
        const bool side = h.count > 0 && h.part[0] == rt::kCylinderSide;
        errors[f].push_back(side ? double(std::abs(LD(h.t[0]) - ref) / ref) : kInfT<double>);
      }
    }
  }
  return {ratio, summarise(errors[0]), summarise(errors[1])};
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Easy rays: both forms within a few ULPs of the closed-form hits (8 epsilons of the root's
// magnitude for axis-aligned cases, 2e-5 in float and 1e-12 in double for the oblique cylinder).

TYPED_TEST(QuadraticFormsTest, SphereEasyCasesMatchClosedForm) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  for (QuadraticForm form : kForms) {
    SCOPED_TRACE(name(form));
    const auto sphere = [&](const V& o, const V& d, const V& c, T r, T tMax = kInfT<T>) {
      return rt::intersectSphere<T>(o, d, c, r, T(0), tMax, form);
    };
    auto h = sphere(V(0, 0, 5), V(0, 0, -1), V(0), T(1));
    ASSERT_EQ(h.count, 2);
    EXPECT_NEAR(h.t[0], T(4), ulps<T>(4));
    EXPECT_NEAR(h.t[1], T(6), ulps<T>(6));
    h = sphere(V(0, 0, 5), V(0, 0, -2), V(0), T(1));  // a direction of length 2 halves t
    ASSERT_EQ(h.count, 2);
    EXPECT_NEAR(h.t[0], T(2), ulps<T>(2));
    EXPECT_NEAR(h.t[1], T(3), ulps<T>(3));
    // (13, 4, 0) towards −x through radius 5 at the origin: x = ±3, t = 10 and 16.
    h = sphere(V(13, 4, 0), V(-1, 0, 0), V(0), T(5));
    ASSERT_EQ(h.count, 2);
    EXPECT_NEAR(h.t[0], T(10), ulps<T>(10));
    EXPECT_NEAR(h.t[1], T(16), ulps<T>(16));
    // The same off the origin, from the other side, along a 3-4-5 diagonal of length 5.
    const V c(T(2.5), T(-1.5), T(4));
    h = sphere(c + V(-15, 4, -20), V(T(0.6), 0, T(0.8)), c, T(5));  // 4 off the line, chord 6
    ASSERT_EQ(h.count, 2);
    EXPECT_NEAR(h.t[0], T(22), ulps<T>(22));
    EXPECT_NEAR(h.t[1], T(28), ulps<T>(28));
    h = sphere(V(T(0.5), 0, 0), V(-1, 0, 0), V(0), T(2));  // from inside: only the exit
    ASSERT_EQ(h.count, 1);
    EXPECT_NEAR(h.t[0], T(2.5), ulps<T>(3));
    h = sphere(V(0, 0, 5), V(0, 0, -1), V(0), T(1), T(5));  // the segment ends between the roots
    ASSERT_EQ(h.count, 1);
    EXPECT_NEAR(h.t[0], T(4), ulps<T>(4));
    EXPECT_EQ(sphere(V(0, 0, 5), V(0, 0, 1), V(0), T(1)).count, 0);          // behind
    EXPECT_EQ(sphere(V(0, T(1.001), 5), V(0, 0, -1), V(0), T(1)).count, 0);  // beside
  }
}

TYPED_TEST(QuadraticFormsTest, CylinderEasyCasesMatchClosedForm) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  for (QuadraticForm form : kForms) {
    SCOPED_TRACE(name(form));
    // Radius 1 around the z axis from z = 0 to z = 2.
    const auto zCyl = [&](const V& o, const V& d, bool caps) {
      return rt::intersectCylinder<T>(o, d, V(0), V(0, 0, 2), T(1), caps, T(0), kInfT<T>, form);
    };
    for (bool caps : {true, false}) {
      SCOPED_TRACE(caps ? "capped" : "open");
      auto h = zCyl(V(-5, 0, 1), V(1, 0, 0), caps);
      ASSERT_EQ(h.count, 2);
      EXPECT_NEAR(h.t[0], T(4), ulps<T>(4));
      EXPECT_NEAR(h.t[1], T(6), ulps<T>(6));
      EXPECT_EQ(h.part[0], rt::kCylinderSide);
      EXPECT_EQ(h.part[1], rt::kCylinderSide);
      h = zCyl(V(-5, T(0.6), 1), V(2, 0, 0), caps);  // x = ±0.8, t = (5 ∓ 0.8)/2
      ASSERT_EQ(h.count, 2);
      EXPECT_NEAR(h.t[0], T(2.1), ulps<T>(8));
      EXPECT_NEAR(h.t[1], T(2.9), ulps<T>(8));
      h = zCyl(V(T(0.5), 0, 1), V(-1, 0, 0), caps);  // from inside: only the exit
      ASSERT_EQ(h.count, 1);
      EXPECT_NEAR(h.t[0], T(1.5), ulps<T>(2));
      EXPECT_EQ(zCyl(V(T(1.001), -5, 1), V(0, 1, 0), caps).count, 0);  // beside
      EXPECT_EQ(zCyl(V(T(1.5), 0, -1), V(0, 0, 1), caps).count, 0);    // parallel, outside
    }
    // The interval logic at the caps is shared: down through the top cap at t = 5, out of the
    // side at t = 6 (z = 4.5 − 0.5t); parallel to the axis, the two caps.
    auto h = zCyl(V(-5, 0, T(4.5)), V(1, 0, T(-0.5)), true);
    ASSERT_EQ(h.count, 2);
    EXPECT_NEAR(h.t[0], T(5), ulps<T>(5));
    EXPECT_EQ(h.part[0], rt::kCylinderTopCap);
    EXPECT_NEAR(h.t[1], T(6), ulps<T>(6));
    EXPECT_EQ(h.part[1], rt::kCylinderSide);
    h = zCyl(V(-5, 0, T(4.5)), V(1, 0, T(-0.5)), false);
    ASSERT_EQ(h.count, 1);
    EXPECT_NEAR(h.t[0], T(6), ulps<T>(6));
    h = zCyl(V(T(0.5), 0, -1), V(0, 0, 1), true);
    ASSERT_EQ(h.count, 2);
    EXPECT_EQ(h.t[0], T(1));
    EXPECT_EQ(h.t[1], T(3));
    EXPECT_EQ(h.part[0], rt::kCylinderBaseCap);
    EXPECT_EQ(h.part[1], rt::kCylinderTopCap);
    // Oblique axis (1, 2, 3) → (2, 4, 5), ŵ = (1, 2, 2)/3: perpendicular to it through its
    // midpoint at t = 5 with |d| = √5, the side 1/√5 either side in t.
    const T tol = std::is_same_v<T, float> ? T(2e-5) : T(1e-12);
    for (bool caps : {true, false}) {
      h = rt::intersectCylinder<T>(V(T(-8.5), 8, 4), V(2, -1, 0), V(1, 2, 3), V(2, 4, 5), T(1),
                                   caps, T(0), kInfT<T>, form);
      ASSERT_EQ(h.count, 2);
      EXPECT_NEAR(h.t[0], T(5 - 1 / std::sqrt(5.0)), tol);
      EXPECT_NEAR(h.t[1], T(5 + 1 / std::sqrt(5.0)), tol);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Far away. From distance D the textbook discriminant b² − 4ac subtracts two numbers of order
// 4D² to get one of order 4r², so its absolute error is of order u·D² and the near root's
// relative error grows like u·D/r, until (in float, D/r ≳ 1/√u ≈ 4000) the discriminant is all
// rounding: then it is 0, negative (a miss) or a multiple of ulp(b²), and the error sits near √u.
// The stable form's discriminant comes from the closest-approach vector and its roots from q
// and c/q, with no cancellation: a few ULPs at any distance.
//
// Measured with these seeds (relative error of the near root in epsilons; 512 rays a distance;
// the tables are printed): the stable form stays within 2.5ε at every D/r from 1e1 to 1e6, in
// float and double, sphere and cylinder alike (medians about 0.4ε), and never misses. The naive
// form's median is 3ε at D/r = 10 and grows in proportion to D/r: in double to 3.9e5ε at 1e6; in
// float to about 1.4e3ε by 1e4, after which it wanders between 47ε and 2.9e3ε (its discriminant is
// then a few multiples of ulp(b²), or 0), and from D/r ≈ 1.8e3 on it loses 2 % to 40 % of the
// hits (negative discriminants; a miss counts as an infinite error, so the max is infinite).
// Asserted: stable max ≤ 4ε and no miss at every distance; naive median ≥ 10× stable median at
// D/r ≥ 1e4 (measured ≥ 110× in float, ≥ 8000× in double); naive median at D/r = 1e6 ≥ 100× that
// at 1e1 in float (measured 990×) and ≥ 1e4× in double (measured 1.1e5×).

namespace {

template <class T>
void checkFarRows(const char* title, const std::vector<DistanceRow>& rows) {
  const double eps = std::numeric_limits<T>::epsilon();
  printTable(title, eps, rows);
  for (const DistanceRow& r : rows) {
    SCOPED_TRACE(testing::Message() << title << ", D/r = " << r.ratio);
    EXPECT_EQ(r.stable.misses, 0);
    EXPECT_LE(r.stable.max, 4 * eps);
    if (r.ratio >= 1e4 * (1 - 1e-9)) {
      EXPECT_GE(r.naive.median, 10 * r.stable.median);
    }
  }
  const double growth = std::is_same_v<T, float> ? 100 : 1e4;
  EXPECT_GE(rows.back().naive.median, growth * rows.front().naive.median) << title;
}

}  // namespace

TYPED_TEST(QuadraticFormsTest, FarSpheresDefeatOnlyTheNaiveForm) {
  using T = TypeParam;
  std::mt19937 rng(20240607);
  std::vector<DistanceRow> rows;
  for (double ratio : distanceRatios()) rows.push_back(sphereRow<T>(ratio, rng));
  checkFarRows<T>(std::is_same_v<T, float> ? "sphere, float" : "sphere, double", rows);
}

TYPED_TEST(QuadraticFormsTest, FarCylinderSidesDefeatOnlyTheNaiveForm) {
  using T = TypeParam;
  std::mt19937 rng(20240608);
  std::vector<DistanceRow> rows;
  for (double ratio : distanceRatios()) rows.push_back(cylinderRow<T>(ratio, rng));
  checkFarRows<T>(std::is_same_v<T, float> ? "cylinder side, float" : "cylinder side, double",
                  rows);
}

// ---------------------------------------------------------------------------------------------
// Near the surface: origins on the sphere or the cylinder's side, or off it along the normal by
// ±1e-8 … 1e-3 (rounded to float), in random directions clear of grazing (|cos| > 0.01). Both
// forms' error bounds must be honest there: no accepted root may be one a hair behind the origin
// that rounding moved forwards, and every accepted root must be a real one. The bounds must not
// be so loose that they lose real hits either: every reference root beyond 1e-2 must be found.

namespace {

// A signed offset of magnitude 1e-8 … 1e-3, log-uniform.
double offset(std::mt19937& rng) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const double magnitude = std::pow(10.0, -8 + 2.5 * (uniform(rng) + 1));
  return std::copysign(magnitude, uniform(rng));
}

struct NearSurfaceTally {
  int tested = 0, accepted = 0, behind = 0, unmatched = 0, lost = 0;
};

void expectHonest(const NearSurfaceTally& t) {
  EXPECT_GT(t.tested, 10000);
  EXPECT_GT(t.accepted, 5000);
  EXPECT_EQ(t.behind, 0);
  EXPECT_EQ(t.unmatched, 0);
  EXPECT_EQ(t.lost, 0);
}

// Both roots of the line's quadratic in long double (no interval), sorted, or none.
std::vector<LD> referenceRoots(const LVec& f, const LVec& d, LD r) {
  const LD a = dot(d, d), bHalf = dot(f, d);
  const LVec l = f - (bHalf / a) * d;
  const LD h = r * r - dot(l, l);
  if (!(h >= 0)) return {};
  const LD c = dot(f, f) - r * r;
  const LD q = -(bHalf + std::copysign(std::sqrt(a * h), bHalf));
  if (q == 0) return {LD(0), LD(0)};
  LD t0 = c / q, t1 = q / a;
  if (t0 > t1) std::swap(t0, t1);
  return {t0, t1};
}

template <class Hits>
void tally(NearSurfaceTally& t, const Hits& hits, const std::vector<LD>& ref, LD farEnough) {
  ++t.tested;
  for (int k = 0; k < hits.count; ++k) {
    ++t.accepted;
    const LD* nearest = nullptr;
    for (const LD& x : ref)
      if (!nearest || std::abs(x - LD(hits.t[k])) < std::abs(*nearest - LD(hits.t[k])))
        nearest = &x;
    if (!nearest || std::abs(*nearest - LD(hits.t[k])) > 1e-3L)
      ++t.unmatched;
    else if (*nearest <= 0)
      ++t.behind;
  }
  for (const LD& x : ref) {
    if (!(x > farEnough)) continue;
    bool found = false;
    for (int k = 0; k < hits.count; ++k) found = found || std::abs(x - LD(hits.t[k])) <= 1e-3L;
    if (!found) ++t.lost;
  }
}

}  // namespace

TEST(QuadraticForms, SphereBoundsAreHonestNearTheSurface) {
  for (float shift : {0.0f, 100.0f}) {
    const vec3 centre = vec3(shift, -0.5f * shift, 0.25f * shift) + vec3(0.25f, -0.5f, 0.125f);
    const float radius = 0.75f;
    const dvec3 c = widen(centre);
    const double r = widen(radius);
    for (QuadraticForm form : kForms) {
      SCOPED_TRACE(testing::Message() << name(form) << ", shift " << shift);
      std::mt19937 rng(11);
      std::uniform_real_distribution<double> uniform(-1.0, 1.0);
      NearSurfaceTally t;
      for (int i = 0; i < 20000; ++i) {
        const dvec3 n = randomDirection(rng);
        const dvec3 w = randomDirection(rng);
        if (std::abs(glm::dot(w, n)) < 0.01) continue;
        const double eps = i % 4 == 0 ? 0.0 : offset(rng);
        const vec3 o(c + (r + eps * r) * n), d(w);
        const auto hits =
            rt::intersectSphere<float>(o, d, centre, radius, 0.0f, kInfT<float>, form);
        tally(t, hits, referenceRoots(lvec(widen(o)) - lvec(c), lvec(widen(d)), LD(r)), 1e-2L);
      }
      expectHonest(t);
    }
  }
}

TEST(QuadraticForms, CylinderBoundsAreHonestNearTheSide) {
  for (float shift : {0.0f, 100.0f}) {
    const vec3 base = vec3(shift, -0.5f * shift, 0.25f * shift) + vec3(0.25f, -0.5f, 0.125f);
    const vec3 top = base + vec3(0.5f, 1.25f, -0.75f);
    const float radius = 0.75f;
    const dvec3 b = widen(base), tp = widen(top);
    const double r = widen(radius);
    const double len = glm::length(tp - b);
    const dvec3 axis = (tp - b) / len;
    dvec3 p1, p2;
    frame(axis, p1, p2);
    const LVec lw =
        (1 / std::sqrt(dot(lvec(tp) - lvec(b), lvec(tp) - lvec(b)))) * (lvec(tp) - lvec(b));
    for (QuadraticForm form : kForms) {
      SCOPED_TRACE(testing::Message() << name(form) << ", shift " << shift);
      std::mt19937 rng(13);
      std::uniform_real_distribution<double> uniform(-1.0, 1.0);
      NearSurfaceTally t;
      for (int i = 0; i < 20000; ++i) {
        const double phi = 3.141592653589793 * uniform(rng);
        const dvec3 n = std::cos(phi) * p1 + std::sin(phi) * p2;
        const double s = len * (0.5 + 0.4 * uniform(rng));  // clear of the rims
        const dvec3 w = randomDirection(rng);
        if (std::abs(glm::dot(w, n)) < 0.01) continue;
        const double eps = i % 4 == 0 ? 0.0 : offset(rng);
        const vec3 o(b + s * axis + (r + eps * r) * n), d(w);
        // The open tube's roots are the infinite cylinder's within the slab: rays meeting the
        // infinite cylinder within 0.01 of a cap plane are skipped (too near the end to tell).
        const LVec g = lvec(widen(o)) - lvec(b), dd = lvec(widen(d));
        std::vector<LD> ref = referenceRoots(g - dot(g, lw) * lw, dd - dot(dd, lw) * lw, LD(r));
        bool nearEnd = false;
        for (LD x : ref) {
          const LD z = dot(g + x * dd, lw);
          nearEnd = nearEnd || std::abs(z) < LD(0.01) || std::abs(z - LD(len)) < LD(0.01);
        }
        if (nearEnd) continue;
        std::erase_if(ref, [&](LD x) {
          const LD z = dot(g + x * dd, lw);
          return z < 0 || z > LD(len);
        });
        const auto hits =
            rt::intersectCylinder<float>(o, d, base, top, radius, false, 0.0f, kInfT<float>, form);
        tally(t, hits, ref, 1e-2L);
      }
      expectHonest(t);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Regression pins: the default form is the stable one, and its results are bit for bit those the
// routines gave before the textbook form was added (hex values rt itself produced, recorded from
// that version with the project's flags: -ffp-contract=off and correctly rounded IEEE operations
// only, so any conforming build reproduces them). A pin says nothing changed, not that the value
// is right: PinnedCasesAgreeWithTheLongDoubleReference checks each against a long-double solution.
// Inputs are the decimal literals as double, converted to T.

namespace {

struct SphereCase {
  dvec3 o, d, c;
  double r;
  int count;
  float tf[2];
  double td[2];
};

struct CylinderCase {
  dvec3 o, d, base, top;
  double r;
  bool caps;
  int count;
  float tf[2];
  double td[2];
  uint8_t part[2];
};

const SphereCase kPinnedSphereCases[] = {
    {{0.3, -0.7, 5.2},
     {-0.11, 0.13, -1.0},
     {0.1, -0.2, 0.05},
     1.3,
     2,
     {0x1.ef53aap+1f, 0x1.93c7d8p+2f},
     {0x1.ef53acc72ca6ap+1, 0x1.93c7db7e0f9d5p+2}},
    {{123.25, -40.5, 77.125},
     {-0.8, 0.25, -0.5},
     {1.5, -2.25, 0.5},
     2.75,
     2,
     {0x1.2b7c64p+7f, 0x1.3697c4p+7f},
     {0x1.2b7c617e3d6efp+7, 0x1.3697c6d263d38p+7}},
    {{0.2, 0.1, -0.3},
     {0.6, -0.3, 0.74},
     {0, 0, 0},
     1.7,
     1,
     {0x1.cc425ep+0f, 0},
     {0x1.cc425df0c06b4p+0, 0}},
    {{3e4, -1e4, 2e4},
     {-3, 1, -2.0001},
     {0.5, 0.5, -0.5},
     0.9,
     2,
     {0x1.387d9ap+13f, 0x1.38801ep+13f},
     {0x1.387d999a50a58p+13, 0x1.38801d41a60c5p+13}},
};

const CylinderCase kPinnedCylinderCases[] = {
    {{-5.5, 0.3, 1.1},
     {1.0, -0.05, 0.02},
     {0, 0, 0},
     {0, 0, 2},
     1,
     true,
     2,
     {0x1.202dfap+2f, 0x1.9ffaep+2f},
     {0x1.202df8e633ac2p+2, 0x1.9ffae2b63506ap+2},
     {0, 0}},
    {{-8.5, 8.1, 4.2},
     {2, -1.1, 0.3},
     {1, 2, 3},
     {2, 4, 5},
     2,
     false,
     2,
     {0x1.103082p+2f, 0x1.5b971p+2f},
     {0x1.103082be6eff2p+2, 0x1.5b970e1c690c2p+2},
     {0, 0}},
    {{0.7, 1.6, 2.1},
     {0.9, 2.1, 1.7},
     {1, 2, 3},
     {2, 4, 5},
     0.8,
     true,
     2,
     {0x1.5d5d5ep-2f, 0x1.666666p+0f},
     {0x1.5d5d5d5d5d5d5p-2, 0x1.6666666666667p+0},
     {1, 2}},
    {{4000.5, -2000.25, 0.7},
     {-2, 0.9999, -0.0003},
     {0.2, 0.1, -0.3},
     {0.8, -1.0, 0.5},
     0.5,
     true,
     2,
     {0x1.f3ec2ep+10f, 0x1.f413d2p+10f},
     {0x1.f3ec2d41d382ap+10, 0x1.f413d2be2c7d4p+10},
     {0, 0}},
};

}  // namespace

TYPED_TEST(QuadraticFormsTest, RegressionPinDefaultIsTheStableFormBitForBit) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  const bool isFloat = std::is_same_v<T, float>;
  int i = 0;
  for (const SphereCase& k : kPinnedSphereCases) {
    SCOPED_TRACE(testing::Message() << "sphere case " << i++);
    const V o(k.o), d(k.d), c(k.c);
    const auto byDefault = rt::intersectSphere<T>(o, d, c, T(k.r), T(0), kInfT<T>);
    const auto stable =
        rt::intersectSphere<T>(o, d, c, T(k.r), T(0), kInfT<T>, QuadraticForm::Stable);
    ASSERT_EQ(byDefault.count, k.count);
    ASSERT_EQ(stable.count, k.count);
    for (int j = 0; j < k.count; ++j) {
      const T expected = isFloat ? T(k.tf[j]) : T(k.td[j]);
      EXPECT_EQ(byDefault.t[j], expected) << j;
      EXPECT_EQ(stable.t[j], expected) << j;
    }
  }
  i = 0;
  for (const CylinderCase& k : kPinnedCylinderCases) {
    SCOPED_TRACE(testing::Message() << "cylinder case " << i++);
    const V o(k.o), d(k.d), base(k.base), top(k.top);
    const auto byDefault =
        rt::intersectCylinder<T>(o, d, base, top, T(k.r), k.caps, T(0), kInfT<T>);
    const auto stable = rt::intersectCylinder<T>(o, d, base, top, T(k.r), k.caps, T(0), kInfT<T>,
                                                 QuadraticForm::Stable);
    ASSERT_EQ(byDefault.count, k.count);
    ASSERT_EQ(stable.count, k.count);
    for (int j = 0; j < k.count; ++j) {
      const T expected = isFloat ? T(k.tf[j]) : T(k.td[j]);
      EXPECT_EQ(byDefault.t[j], expected) << j;
      EXPECT_EQ(stable.t[j], expected) << j;
      EXPECT_EQ(byDefault.part[j], k.part[j]) << j;
      EXPECT_EQ(stable.part[j], k.part[j]) << j;
    }
  }
}

namespace {

// Every hit of the capped or open cylinder, in long double from the values T saw: the side's two
// roots of the infinite cylinder kept within the slab, and each cap plane's crossing kept within
// the radius; sorted by t, with the part (side 0, base cap 1, top cap 2).
struct LdHit {
  LD t;
  int part;
};

std::vector<LdHit> referenceCylinderHits(const dvec3& o, const dvec3& d, const dvec3& base,
                                         const dvec3& top, double r, bool caps) {
  const LVec axis = lvec(top) - lvec(base);
  const LD len = std::sqrt(dot(axis, axis));
  const LVec w = (1 / len) * axis;
  const LVec g = lvec(o) - lvec(base), dd = lvec(d);
  std::vector<LdHit> hits;
  for (LD t : referenceRoots(g - dot(g, w) * w, dd - dot(dd, w) * w, LD(r))) {
    const LD z = dot(g + t * dd, w);
    if (z >= 0 && z <= len) hits.push_back({t, 0});
  }
  if (caps && dot(dd, w) != 0)
    for (int cap = 1; cap <= 2; ++cap) {
      const LD t = ((cap == 1 ? LD(0) : len) - dot(g, w)) / dot(dd, w);
      const LVec radial = (g + t * dd) - dot(g + t * dd, w) * w;
      if (dot(radial, radial) <= LD(r) * LD(r)) hits.push_back({t, cap});
    }
  std::erase_if(hits, [](const LdHit& h) { return h.t <= 0; });
  std::sort(hits.begin(), hits.end(), [](const LdHit& a, const LdHit& b) { return a.t < b.t; });
  return hits;
}

}  // namespace

// The pins' independent check: each pinned t against the long-double roots for exactly the inputs T
// saw. The stable form's roots carry a few roundings of t itself and of the inputs' differences,
// whose rounding moves t by at most (|o − c| / |d|)·u: 16u (8 ULPs) of max(t, |o − c| / |d|) covers
// that with a margin of 4 over the worst measured (the far cases at 3.7e4 and 4.5e3 included); a
// wrong root or part is off by far more.
TYPED_TEST(QuadraticFormsTest, PinnedCasesAgreeWithTheLongDoubleReference) {
  using T = TypeParam;
  using V = glm::vec<3, T>;
  const bool isFloat = std::is_same_v<T, float>;
  const LD u = LD(std::numeric_limits<T>::epsilon()) / 2;
  int i = 0;
  for (const SphereCase& k : kPinnedSphereCases) {
    SCOPED_TRACE(testing::Message() << "sphere case " << i++);
    const V o(k.o), d(k.d), c(k.c);
    const std::vector<LD> ref =
        referenceRoots(lvec(widen(o)) - lvec(widen(c)), lvec(widen(d)), LD(widen(T(k.r))));
    std::vector<LD> ahead;
    for (LD t : ref)
      if (t > 0) ahead.push_back(t);
    ASSERT_EQ(int(ahead.size()), k.count);
    const LD reach =
        std::sqrt(dot(lvec(widen(o)) - lvec(widen(c)), lvec(widen(o)) - lvec(widen(c))) /
                  dot(lvec(widen(d)), lvec(widen(d))));
    for (int j = 0; j < k.count; ++j) {
      const LD pinned = isFloat ? LD(k.tf[j]) : LD(k.td[j]);
      EXPECT_LE(std::abs(pinned - ahead[size_t(j)]), 16 * u * std::max(ahead[size_t(j)], reach))
          << j;
    }
  }
  i = 0;
  for (const CylinderCase& k : kPinnedCylinderCases) {
    SCOPED_TRACE(testing::Message() << "cylinder case " << i++);
    const V o(k.o), d(k.d), base(k.base), top(k.top);
    const std::vector<LdHit> ref =
        referenceCylinderHits(widen(o), widen(d), widen(base), widen(top), widen(T(k.r)), k.caps);
    ASSERT_EQ(int(ref.size()), k.count);
    const LD reach =
        std::sqrt(dot(lvec(widen(o)) - lvec(widen(base)), lvec(widen(o)) - lvec(widen(base))) /
                  dot(lvec(widen(d)), lvec(widen(d))));
    for (int j = 0; j < k.count; ++j) {
      const LD pinned = isFloat ? LD(k.tf[j]) : LD(k.td[j]);
      EXPECT_LE(std::abs(pinned - ref[size_t(j)].t), 16 * u * std::max(ref[size_t(j)].t, reach))
          << j;
      EXPECT_EQ(ref[size_t(j)].part, int(k.part[j])) << j;
    }
  }
}
