// Ray/sphere intersection as a plain function: used by Embree's user geometry and by any
// backend without Embree. Templated on the precision (float, or double for a reference).
#pragma once

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "float_error.h"
#include "quadratic_form.h"

namespace rt {

template <class T>
struct SphereRoots {
  int count = 0;  // roots in the accepted interval, in increasing order
  T t[2] = {0, 0};
};

namespace sphere_detail {

// The textbook solution, cancellation and all: a = d·d, b = 2 f·d, c = f·f − r²,
// disc = b² − 4ac, t = (−b ∓ √disc) / 2a, with f = o − centre. Only for comparison with the
// stable form. Far from the sphere (|f| ≫ r) b² and 4ac agree in nearly all their digits: disc
// has an absolute error of order u·|f|²|d|² against a value of order r²|d|², so it loses about
// log₂(|f|²/r²) bits (all of them in float once |f|/r passes about 4000) and the roots' relative
// error grows like u·|f|/r. Near the surface (c ≈ 0) the root near 0 is −b ± √disc with
// √disc ≈ |b|, a second cancellation.
//
// Error bounds, absolute, with u the unit roundoff, F = Σ|fᵢ||dᵢ| and every input exact (f is
// rounded once from o − centre, |δfᵢ| ≤ u|fᵢ|):
//   δa ≤ γ₃·a;  δb ≤ 2γ₅·F (the dot product's γ₃, f's rounding, and F's own rounding);
//   δc ≤ γ₆·(f·f + r²), as for the stable form;
//   b²: δb·(2|b| + δb) from b's error plus u·b² from the product;
//   4ac (4a is exact): 4(a·δc + |c|·δa + δa·δc) plus u·4a|c|;
//   disc = b² − 4ac: the sum of those two plus u·|disc|. This is the term that grows: both products
//   carry errors of order u·|f|²|d|² however small disc is.
//   √disc: min(√δdisc, δdisc/√disc) (|√x − √y| ≤ |x − y|/√x and ≤ √|x − y|) plus u·√disc;
//   n = −b ∓ √disc: δb + δ√disc + u·|n|;
//   t = n/2a (2a exact): (δn/2a + |t|·δa/a)/(1 − δa/a), whatever δn/|n| is; doubled here (as
//   δa/a ≤ γ₃ the factor needs only be 1 + 2γ₃), plus u·|t| for the division.
// A root is accepted, as by the stable form, when it lies in (tMin, tMax) and beyond its own
// error bound from 0.
template <class T>
SphereRoots<T> intersectSphereNaive(const glm::vec<3, T>& o, const glm::vec<3, T>& d,
                                    const glm::vec<3, T>& center, T radius, T tMin, T tMax) {
  SphereRoots<T> result;
  const glm::vec<3, T> f = o - center;
  const T a = glm::dot(d, d);
  if (!(a > T(0))) return result;
  const T b = T(2) * glm::dot(f, d);
  const T r2 = radius * radius;
  const T ff = glm::dot(f, f);
  const T c = ff - r2;
  const T b2 = b * b;
  const T ac4 = T(4) * a * c;
  const T disc = b2 - ac4;
  if (disc < T(0)) return result;
  const T root = std::sqrt(disc);
  const T twoA = T(2) * a;
  const T n[2] = {-b - root, -b + root};  // a > 0: the roots n/2a in increasing order

  const T aError = gamma<T>(3) * a;
  const T bError = T(2) * gamma<T>(5) * glm::dot(glm::abs(f), glm::abs(d));
  const T cError = gamma<T>(6) * (ff + r2);
  const T discError = bError * (T(2) * std::abs(b) + bError) +
                      T(4) * (a * cError + std::abs(c) * aError + aError * cError) +
                      gamma<T>(1) * (b2 + std::abs(ac4) + disc);
  const T rootError =
      (root > T(0) ? std::min(std::sqrt(discError), discError / root) : std::sqrt(discError)) +
      gamma<T>(1) * root;
  for (T ni : n) {
    const T t = ni / twoA;
    const T nError = bError + rootError + gamma<T>(1) * std::abs(ni);
    const T tError = T(2) * (nError / twoA + std::abs(t) * gamma<T>(3)) + gamma<T>(1) * std::abs(t);
    if (t > tMin && t > tError && t < tMax) result.t[result.count++] = t;
  }
  return result;
}

}  // namespace sphere_detail

namespace sphere_detail {

// QuadraticForm::Stable: the cancellation-free form of Ray Tracing Gems ch. 7, the discriminant
// from the closest-approach vector, one root from q, the other from c/q.
template <class T>
SphereRoots<T> intersectSphereStable(const glm::vec<3, T>& o, const glm::vec<3, T>& d,
                                     const glm::vec<3, T>& center, T radius, T tMin, T tMax) {
  SphereRoots<T> result;
  const glm::vec<3, T> f = o - center;
  const T a = glm::dot(d, d);
  if (!(a > T(0))) return result;
  const T bHalf = -glm::dot(f, d);               // −b/2
  const glm::vec<3, T> l = f + (bHalf / a) * d;  // centre to the point of closest approach
  const T r2 = radius * radius;
  const T disc = a * (r2 - glm::dot(l, l));  // a·(discriminant/4), no catastrophic b² − ac
  if (disc < T(0)) return result;
  const T c = glm::dot(f, f) - r2;
  const T q = bHalf + std::copysign(std::sqrt(disc), bHalf);
  if (q == T(0)) return result;  // the ray starts at the centre of a zero-radius sphere
  T t0 = c / q;
  T t1 = q / a;
  if (t0 > t1) std::swap(t0, t1);
  // Bound on a root's error: c carries most of it (|f|² and r² rounded, then subtracted).
  const T cError = gamma<T>(6) * (glm::dot(f, f) + r2);
  const T base = cError / std::abs(q);
  for (T t : {t0, t1}) {
    const T tError = base + gamma<T>(8) * std::abs(t);
    if (t > tMin && t > tError && t < tMax) result.t[result.count++] = t;
  }
  return result;
}

// The one crossing of a ray whose origin is strictly inside the sphere, or none when it lies
// outside (tMin, tMax), the origin is not strictly inside, or the crossing may be the surface the
// ray has just left. Decided in the wider precision W: f = o − centre, f·f, r² and c = f·f − r²
// err by at most γ₆(f·f + r²) there (the stable form's bound, with W's unit roundoff), so
// c < −γ₆(f·f + r²) proves the origin inside; an origin moved inside by offsetRayOrigin is inside
// by at least an ULP of float, 2^29 times that bound. Inside, b'² − a·c (b' = −f·d) is a sum of
// two non-negative terms, without the cancellation that rounds a(r² − |l|²) to nothing for a ray
// within about √ε of the tangent plane. A ray heading into the sphere leaves it at the far root
// (b' + √disc)/a, whose size owes nothing to c; "into" is b' ≥ −γ₈·Σ(|oᵢ| + |centreᵢ|)|dᵢ|, which
// takes in the rays T cannot tell from tangent (the spawning side was chosen by a float normal
// that differs from f's direction by T's rounding of the hit point). A ray heading out leaves at
// the near root c/(b' − √disc), the origin's own distance from the surface: it is kept only where
// the origin is inside by more than T's bound on c (γ₈(f·f + r²), the stable form's γ₆ and the
// root's own roundings), as the stable form keeps it. Nearer than that, the origin may stand on
// the surface a ray leaves outward, rounded inside (a fixed offset below one ULP does that).
template <class T>
SphereRoots<T> exitFromInside(const glm::vec<3, T>& o, const glm::vec<3, T>& d,
                              const glm::vec<3, T>& center, T radius, T tMin, T tMax) {
  using W = WiderFloat<T>;
  using V = glm::vec<3, W>;
  SphereRoots<T> result;
  const V f = V(o) - V(center);
  const W ff = glm::dot(f, f), r2 = W(radius) * W(radius);
  const W c = ff - r2;
  if (!(c < -gamma<W>(6) * (ff + r2))) return result;
  const V dw(d);
  const W a = glm::dot(dw, dw);
  if (!(a > W(0))) return result;
  const W bHalf = -glm::dot(f, dw);
  const bool heading =
      bHalf >= -W(gamma<T>(8)) * glm::dot(glm::abs(V(o)) + glm::abs(V(center)), glm::abs(dw));
  if (!heading && !(-c > W(gamma<T>(8)) * (ff + r2))) return result;
  const W root = std::sqrt(bHalf * bHalf - a * c);
  const T t = T(bHalf >= W(0) ? (bHalf + root) / a : c / (bHalf - root));
  if (t > tMin && t < tMax) result.t[result.count++] = t;
  return result;
}

}  // namespace sphere_detail

// Roots of |o + t·d − c|² = r² with t in (tMin, tMax). By default by the cancellation-free form
// (sphere_detail::intersectSphereStable). A root within its own error bound of 0 is rejected, so
// a ray spawned from the sphere (origin offset by the hit's error bound) never re-hits it. Where
// that finds nothing for a ray whose origin is strictly inside, the ray's exit is found by
// sphere_detail::exitFromInside: a shadow ray leaving the inside nearly tangentially (its
// discriminant rounded away, or its far root rejected by the bound meant for the near one) still
// meets the surface it has to cross. QuadraticForm::Naive solves the textbook quadratic instead
// (sphere_detail::intersectSphereNaive), with its own, larger error bound, and no such rescue:
// it stays the textbook formula, for comparison.
template <class T>
SphereRoots<T> intersectSphere(const glm::vec<3, T>& o, const glm::vec<3, T>& d,
                               const glm::vec<3, T>& center, T radius, T tMin, T tMax,
                               QuadraticForm form = QuadraticForm::Stable) {
  if (form == QuadraticForm::Naive)
    return sphere_detail::intersectSphereNaive(o, d, center, radius, tMin, tMax);
  const SphereRoots<T> roots =
      sphere_detail::intersectSphereStable(o, d, center, radius, tMin, tMax);
  if (roots.count > 0) return roots;
  return sphere_detail::exitFromInside(o, d, center, radius, tMin, tMax);
}

}  // namespace rt
