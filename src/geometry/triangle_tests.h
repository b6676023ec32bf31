// Six ray/triangle intersection tests as plain function templates on the precision T (float, or
// double for a reference): the textbook plane-then-inside test in three variants (3-D edge tests,
// area ratios, 2-D edge tests after dropping an axis), Möller–Trumbore (1997) as published and with
// the common ε padding, and the watertight test of Woop, Benthin and Wald (JCGT 2(1), 2013). The
// classic methods are written as taught, weaknesses included, so that benchmarks and the stability
// suite measure them as they are used; only the watertight test promises that a ray through an edge
// shared by two triangles hits at least one of them. No allocation, no virtual calls, no
// exceptions.
//
// Conventions shared by every method:
//  - A hit has t in the open interval (tMin, tMax); the ray is o + t·d (d need not be unit).
//  - Barycentrics (u, v) are the weights of B and C: the hit point is (1 − u − v)·A + u·B + v·C,
//    so shading does not depend on which method found the hit.
//  - Two-sided: either winding (either side of the triangle) hits.
//  - A ray parallel to the triangle's plane (N·d or the determinant exactly 0) misses, and so does
//    a degenerate (zero-area) triangle.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string_view>
#include <type_traits>
#include <utility>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "enum_names.h"
#include "float_error.h"

namespace rt {

enum class TriangleTest {
  InsideOutside,
  Barycentric,
  Projection,
  MollerTrumbore,
  MollerTrumboreEps,
  Watertight
};

// Every method, in declaration order, with its name: for suites and benchmarks that loop over them,
// and for `--tri-test`.
inline constexpr EnumName<TriangleTest> kTriangleTestNames[] = {
    {"inside-outside", TriangleTest::InsideOutside},
    {"barycentric", TriangleTest::Barycentric},
    {"projection", TriangleTest::Projection},
    {"moller-trumbore", TriangleTest::MollerTrumbore},
    {"moller-trumbore-eps", TriangleTest::MollerTrumboreEps},
    {"watertight", TriangleTest::Watertight}};
inline constexpr auto kTriangleTests = [] {
  std::array<TriangleTest, std::size(kTriangleTestNames)> methods{};
  for (size_t i = 0; i < methods.size(); ++i) methods[i] = kTriangleTestNames[i].value;
  return methods;
}();

// The names are literals, so the view's data is NUL-terminated.
inline const char* triangleTestName(TriangleTest method) {
  return nameOf(kTriangleTestNames, method).data();
}

// "inside-outside", "barycentric", … exactly (case-sensitive); anything else is nullopt.
inline std::optional<TriangleTest> triangleTestFromName(std::string_view name) {
  return enumFromName(kTriangleTestNames, name);
}

template <class T>
struct TriangleHit {
  bool hit = false;
  T t = 0, u = 0, v = 0;  // point = (1 − u − v)·A + u·B + v·C
};

// The padding of moller-trumbore-eps's barycentric bounds, the same in every precision.
template <class T>
inline constexpr T kMollerTrumboreEpsilon = T(1e-5);

// The barycentric method's tolerance on |α + β + γ − 1|. Inside the triangle the sum is 1 exactly;
// rounding leaves a few ULPs of 1 per area, scaled by L²/|N| (L the longest edge), which is ≤ 5.5
// when every angle is ≥ 20° and grows as the triangle thins (about 3 float ULPs were measured at
// worst on such triangles). 1e-5 (~84 float ULPs) and 1e-12 (~4500 double ULPs) keep interior
// points passing down to slivers with L²/|N| of a few tens. Outside, the sum is 1 + 2|λ| for the
// negative barycentric λ, so points up to λ = −tolerance/2 beyond an edge pass too: the price of
// testing a sum of unsigned areas.
template <class T>
inline constexpr T kBarycentricSumTolerance = T(1e-12);
template <>
inline constexpr float kBarycentricSumTolerance<float> = float(1e-5);

namespace triangle_detail {

// Whether o lies on the plane through a, b, c within the rounding of computing its distance in
// the next wider precision (double for float, long double for double): |n·(o − a)| against
// 16 ε_wide · |n|·|o − a|, n = (b − a) × (c − a).
template <class T>
bool originOnPlane(const glm::vec<3, T>& o, const glm::vec<3, T>& a, const glm::vec<3, T>& b,
                   const glm::vec<3, T>& c) {
  using W =
      std::conditional_t<(std::numeric_limits<T>::digits < std::numeric_limits<double>::digits),
                         double, long double>;
  const W e1[3] = {W(b.x) - W(a.x), W(b.y) - W(a.y), W(b.z) - W(a.z)};
  const W e2[3] = {W(c.x) - W(a.x), W(c.y) - W(a.y), W(c.z) - W(a.z)};
  const W r[3] = {W(o.x) - W(a.x), W(o.y) - W(a.y), W(o.z) - W(a.z)};
  const W n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                  e1[0] * e2[1] - e1[1] * e2[0]};
  const W distance = n[0] * r[0] + n[1] * r[1] + n[2] * r[2];
  const W nn = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  const W rr = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  return std::abs(distance) <= W(16) * std::numeric_limits<W>::epsilon() * nn * rr;
}

// The ray's crossing of the plane through a, b, c, t = ((a − o)·N)/(d·N), N = (b − a) × (c − a),
// in double from float inputs: the edge differences are exact there (for vertices within 2^29 of
// each other in magnitude) and N carries double's rounding, 2^29 finer than float's, so N keeps
// its direction on a needle of aspect 1e5, where a float N tilts by about ε·aspect. NaN when the
// ray is parallel to the plane.
inline double planeCrossing(const glm::vec3& o, const glm::vec3& d, const glm::vec3& a,
                            const glm::vec3& b, const glm::vec3& c) {
  const glm::dvec3 A(a), e1 = glm::dvec3(b) - A, e2 = glm::dvec3(c) - A;
  const glm::dvec3 n = glm::cross(e1, e2);
  const double nd = glm::dot(glm::dvec3(d), n);
  return nd == 0.0 ? std::numeric_limits<double>::quiet_NaN() : glm::dot(A - glm::dvec3(o), n) / nd;
}

template <class T>
struct PlaneHit {
  bool hit = false;
  T t = 0;
  glm::vec<3, T> q{T(0)};  // o + t·d
  glm::vec<3, T> n{T(0)};  // (B − A) × (C − A)
};

// The supporting plane N·P + d_plane = 0 with N = (B − A) × (C − A), unnormalised (its length is
// twice the triangle's area, which the callers divide out), d_plane = −N·A, and the ray's crossing
// t = −(N·o + d_plane)/(N·d).
template <class T>
PlaneHit<T> hitSupportingPlane(const glm::vec<3, T>& o, const glm::vec<3, T>& d,
                               const glm::vec<3, T>& a, const glm::vec<3, T>& b,
                               const glm::vec<3, T>& c, T tMin, T tMax) {
  PlaneHit<T> result;
  const glm::vec<3, T> n = glm::cross(b - a, c - a);
  const T nd = glm::dot(n, d);
  if (nd == T(0)) return result;  // parallel to the plane, or a degenerate triangle (N = 0)
  const T dPlane = -glm::dot(n, a);
  const T t = -(glm::dot(n, o) + dPlane) / nd;
  if (!(t > tMin && t < tMax)) return result;  // also rejects a NaN t
  result.hit = true;
  result.t = t;
  result.q = o + t * d;
  result.n = n;
  return result;
}

// The axis of v's largest component (the first of equals).
template <class T>
int dominantAxis(const glm::vec<3, T>& v) {
  const glm::vec<3, T> av = glm::abs(v);
  if (av.x >= av.y && av.x >= av.z) return 0;
  return av.y >= av.z ? 1 : 2;
}

// Möller–Trumbore with the barycentric bounds padded by eps (0: the published test).
template <class T>
TriangleHit<T> mollerTrumbore(const glm::vec<3, T>& o, const glm::vec<3, T>& d,
                              const glm::vec<3, T>& a, const glm::vec<3, T>& b,
                              const glm::vec<3, T>& c, T tMin, T tMax, T eps) {
  using Vec = glm::vec<3, T>;
  TriangleHit<T> result;
  const Vec e1 = b - a, e2 = c - a;
  const Vec p = glm::cross(d, e2);
  const T det = glm::dot(e1, p);
  if (det == T(0)) return result;  // only exact parallelism is culled: two-sided, grazing rays kept
  const T invDet = T(1) / det;
  const Vec s = o - a;
  const T u = glm::dot(s, p) * invDet;
  if (u < -eps || u > T(1) + eps) return result;
  const Vec q = glm::cross(s, e1);
  const T v = glm::dot(d, q) * invDet;
  if (v < -eps || u + v > T(1) + eps) return result;
  const T t = glm::dot(e2, q) * invDet;
  if (!(t > tMin && t < tMax)) return result;
  return {true, t, u, v};
}

}  // namespace triangle_detail

// Plane hit, then Q = o + t·d is inside when it lies on the inner side of all three edges:
// [(B−A)×(Q−A)]·N ≥ 0, [(C−B)×(Q−B)]·N ≥ 0, [(A−C)×(Q−C)]·N ≥ 0. Testing against N itself makes it
// two-sided (each value has the sign of N·N > 0 inside, whichever way the ray comes). Each value is
// twice the area of the sub-triangle opposite a vertex times |N|, so u = [(A−C)×(Q−C)]·N / N·N
// (opposite B) and v = [(B−A)×(Q−A)]·N / N·N (opposite C).
template <class T>
TriangleHit<T> intersectInsideOutside(const glm::vec<3, T>& o, const glm::vec<3, T>& d,
                                      const glm::vec<3, T>& a, const glm::vec<3, T>& b,
                                      const glm::vec<3, T>& c, T tMin, T tMax) {
  const triangle_detail::PlaneHit<T> plane =
      triangle_detail::hitSupportingPlane(o, d, a, b, c, tMin, tMax);
  if (!plane.hit) return {};
  const glm::vec<3, T>& q = plane.q;
  const glm::vec<3, T>& n = plane.n;
  const T edgeAB = glm::dot(glm::cross(b - a, q - a), n);
  const T edgeBC = glm::dot(glm::cross(c - b, q - b), n);
  const T edgeCA = glm::dot(glm::cross(a - c, q - c), n);
  if (!(edgeAB >= T(0) && edgeBC >= T(0) && edgeCA >= T(0))) return {};
  const T nn = glm::dot(n, n);
  return {true, plane.t, edgeCA / nn, edgeAB / nn};
}

// Plane hit, then area ratios from the lengths of the sub-triangles' cross products:
// α = |(B−Q)×(C−Q)|/|N|, β = |(C−Q)×(A−Q)|/|N|, γ = |(A−Q)×(B−Q)|/|N|, all ≥ 0 by construction;
// inside when |α + β + γ − 1| ≤ kBarycentricSumTolerance<T>. u = β, v = γ. The lengths lose the
// sign, so a point accepted just outside an edge reports |λ| for its negative barycentric λ.
template <class T>
TriangleHit<T> intersectBarycentric(const glm::vec<3, T>& o, const glm::vec<3, T>& d,
                                    const glm::vec<3, T>& a, const glm::vec<3, T>& b,
                                    const glm::vec<3, T>& c, T tMin, T tMax) {
  const triangle_detail::PlaneHit<T> plane =
      triangle_detail::hitSupportingPlane(o, d, a, b, c, tMin, tMax);
  if (!plane.hit) return {};
  const glm::vec<3, T>& q = plane.q;
  const T area2 = glm::length(plane.n);  // > 0: N·d ≠ 0
  const T alpha = glm::length(glm::cross(b - q, c - q)) / area2;
  const T beta = glm::length(glm::cross(c - q, a - q)) / area2;
  const T gamma = glm::length(glm::cross(a - q, b - q)) / area2;
  if (!(std::abs(alpha + beta + gamma - T(1)) <= kBarycentricSumTolerance<T>)) return {};
  return {true, plane.t, beta, gamma};
}

// Plane hit, then drop N's dominant axis k and work in the plane of the other two, (i, j) =
// (k+1, k+2) mod 3 (cyclic, so the projected triangle keeps the sign of N_k): the 2-D edge
// functions of Q against BC, CA and AB are twice the signed sub-triangle areas, inside when none
// has the opposite sign to the projected triangle's own area; u and v are their ratios to it.
template <class T>
TriangleHit<T> intersectProjection(const glm::vec<3, T>& o, const glm::vec<3, T>& d,
                                   const glm::vec<3, T>& a, const glm::vec<3, T>& b,
                                   const glm::vec<3, T>& c, T tMin, T tMax) {
  using Vec = glm::vec<3, T>;
  const triangle_detail::PlaneHit<T> plane =
      triangle_detail::hitSupportingPlane(o, d, a, b, c, tMin, tMax);
  if (!plane.hit) return {};
  const Vec& q = plane.q;
  const int k = triangle_detail::dominantAxis(plane.n);
  const int i = (k + 1) % 3, j = (k + 2) % 3;
  // Twice the signed area of (p, r, s) projected onto the (i, j) plane.
  const auto edge = [i, j](const Vec& p, const Vec& r, const Vec& s) {
    return (r[i] - p[i]) * (s[j] - p[j]) - (r[j] - p[j]) * (s[i] - p[i]);
  };
  const T area = edge(a, b, c);
  if (area == T(0)) return {};
  const T wA = edge(b, c, q), wB = edge(c, a, q), wC = edge(a, b, q);
  const bool inside = area > T(0) ? (wA >= T(0) && wB >= T(0) && wC >= T(0))
                                  : (wA <= T(0) && wB <= T(0) && wC <= T(0));
  if (!inside) return {};
  return {true, plane.t, wB / area, wC / area};
}

// Möller and Trumbore (1997): t, u, v from Cramer's rule on o + t·d = A + u(B−A) + v(C−A);
// misses only when the determinant is exactly 0, then u ≥ 0, v ≥ 0, u + v ≤ 1.
template <class T>
TriangleHit<T> intersectMollerTrumbore(const glm::vec<3, T>& o, const glm::vec<3, T>& d,
                                       const glm::vec<3, T>& a, const glm::vec<3, T>& b,
                                       const glm::vec<3, T>& c, T tMin, T tMax) {
  return triangle_detail::mollerTrumbore(o, d, a, b, c, tMin, tMax, T(0));
}

// Möller–Trumbore with u ≥ −ε, v ≥ −ε, u + v ≤ 1 + ε (ε = kMollerTrumboreEpsilon): the usual
// patch for cracks, which instead hits both triangles along a shared edge and a thin band outside
// every edge.
template <class T>
TriangleHit<T> intersectMollerTrumboreEps(const glm::vec<3, T>& o, const glm::vec<3, T>& d,
                                          const glm::vec<3, T>& a, const glm::vec<3, T>& b,
                                          const glm::vec<3, T>& c, T tMin, T tMax) {
  return triangle_detail::mollerTrumbore(o, d, a, b, c, tMin, tMax, kMollerTrumboreEpsilon<T>);
}

// Woop, Benthin and Wald (2013). The ray's dominant axis becomes z (kx, ky swapped when d_kz < 0 so
// the winding is kept); the vertices, translated by −o, are sheared so the ray runs along +z from
// the origin, where the 2-D edge functions U (of B, C), V (of C, A), W (of A, B) decide the hit.
// Each edge function depends only on its edge's two vertices, so two triangles sharing an edge
// compute exactly negated values for it and a ray through the edge cannot miss both. An edge
// function exactly 0 is recomputed with the products in double (the paper's fallback; nothing to
// do when T is already that precise). U, V, W are −2× the signed areas opposite A, B, C in the
// sheared plane, so over det = U + V + W they weight A, B, C: u = V/det, v = W/det.
template <class T>
TriangleHit<T> intersectWatertight(const glm::vec<3, T>& o, const glm::vec<3, T>& d,
                                   const glm::vec<3, T>& a, const glm::vec<3, T>& b,
                                   const glm::vec<3, T>& c, T tMin, T tMax) {
  using Vec = glm::vec<3, T>;
  TriangleHit<T> result;
  const int kz = triangle_detail::dominantAxis(d);
  int kx = (kz + 1) % 3, ky = (kx + 1) % 3;
  if (d[kz] == T(0)) return result;  // d = 0: no ray
  if (d[kz] < T(0)) std::swap(kx, ky);
  const T sx = d[kx] / d[kz], sy = d[ky] / d[kz], sz = T(1) / d[kz];
  const Vec pa = a - o, pb = b - o, pc = c - o;
  const T ax = pa[kx] - sx * pa[kz], ay = pa[ky] - sy * pa[kz];
  const T bx = pb[kx] - sx * pb[kz], by = pb[ky] - sy * pb[kz];
  const T cx = pc[kx] - sx * pc[kz], cy = pc[ky] - sy * pc[kz];
  T eu = cx * by - cy * bx;
  T ev = ax * cy - ay * cx;
  T ew = bx * ay - by * ax;
  if constexpr (std::numeric_limits<T>::digits < std::numeric_limits<double>::digits) {
    // Exactly 0 may be a rounded product difference: in double the products of floats are exact.
    if (eu == T(0) || ev == T(0) || ew == T(0)) {
      eu = T(double(cx) * double(by) - double(cy) * double(bx));
      ev = T(double(ax) * double(cy) - double(ay) * double(cx));
      ew = T(double(bx) * double(ay) - double(by) * double(ax));
    }
  }
  // Two-sided: outside only when the signs are mixed (zeros, on an edge, count as either side).
  if ((eu < T(0) || ev < T(0) || ew < T(0)) && (eu > T(0) || ev > T(0) || ew > T(0))) return result;
  const T det = eu + ev + ew;
  if (det == T(0)) return result;  // the ray lies in the triangle's plane, or a degenerate triangle
  const T az = sz * pa[kz], bz = sz * pb[kz], cz = sz * pc[kz];
  const T tScaled = eu * az + ev * bz + ew * cz;
  const T rcpDet = T(1) / det;
  const T tEdge = tScaled * rcpDet;
  // The edge functions decide the hit; t comes from the plane. Σ e·z / det carries the edge
  // functions' rounding, relative to det, into t: on a needle of aspect 1e3 that is already more
  // than 8ε/sin θ (stability case S7). In float, t is taken from the plane in double, and the
  // range is checked on that t, so a closest-hit search ranks candidates by one estimate.
  T t = tEdge;
  if constexpr (std::is_same_v<T, float>) {
    const float tPlane = float(triangle_detail::planeCrossing(o, d, a, b, c));
    if (tPlane == tPlane) t = tPlane;  // NaN only where the double ray is parallel to the plane
  } else {
    // The range check before dividing, in det's sign (the paper's xorf with det's sign bit).
    const T tSigned = det < T(0) ? -tScaled : tScaled, detAbs = std::abs(det);
    if (!(tSigned > tMin * detAbs && tSigned < tMax * detAbs)) return result;
  }
  if (!(t > tMin && t < tMax)) return result;  // the rounded quotient can land on a bound
  // A ray leaving a point exactly on the triangle's plane (a zero offset, where the point is
  // exact) computes a tiny t of either sign from the shear's rounding. Where the edge functions'
  // t is within its rounding bound of 0 (pbrt's bound for this shear: Pharr, Jakob, Humphreys,
  // 3rd ed., 3.9.6), the origin's distance to the plane, in higher precision, decides: on the
  // plane, no hit. Grazing rays from afar also have a large bound (it grows as 1/det) but lie off
  // the plane, so they keep their hits.
  const T maxZ = std::max({std::abs(az), std::abs(bz), std::abs(cz)});
  const T maxX = std::max({std::abs(ax), std::abs(bx), std::abs(cx)});
  const T maxY = std::max({std::abs(ay), std::abs(by), std::abs(cy)});
  const T deltaZ = gamma<T>(3) * maxZ, deltaX = gamma<T>(5) * (maxX + maxZ),
          deltaY = gamma<T>(5) * (maxY + maxZ);
  const T deltaE = T(2) * (gamma<T>(2) * maxX * maxY + deltaY * maxX + deltaX * maxY);
  const T maxE = std::max({std::abs(eu), std::abs(ev), std::abs(ew)});
  const T deltaT =
      T(3) * (gamma<T>(3) * maxE * maxZ + deltaE * maxZ + deltaZ * maxE) * std::abs(rcpDet);
  if (tEdge <= deltaT && triangle_detail::originOnPlane(o, a, b, c)) return result;
  return {true, t, ev * rcpDet, ew * rcpDet};
}

// Ray o + t·d against triangle (a, b, c), hits with t in (tMin, tMax), by the named method.
template <class T>
TriangleHit<T> intersectTriangle(TriangleTest method, const glm::vec<3, T>& o,
                                 const glm::vec<3, T>& d, const glm::vec<3, T>& a,
                                 const glm::vec<3, T>& b, const glm::vec<3, T>& c, T tMin, T tMax) {
  switch (method) {
    case TriangleTest::InsideOutside: return intersectInsideOutside(o, d, a, b, c, tMin, tMax);
    case TriangleTest::Barycentric: return intersectBarycentric(o, d, a, b, c, tMin, tMax);
    case TriangleTest::Projection: return intersectProjection(o, d, a, b, c, tMin, tMax);
    case TriangleTest::MollerTrumbore: return intersectMollerTrumbore(o, d, a, b, c, tMin, tMax);
    case TriangleTest::MollerTrumboreEps:
      return intersectMollerTrumboreEps(o, d, a, b, c, tMin, tMax);
    case TriangleTest::Watertight: return intersectWatertight(o, d, a, b, c, tMin, tMax);
  }
  return {};
}

}  // namespace rt
