// Ray/finite-cylinder intersection as plain functions, in the cylinder's object space: used by
// Embree's user geometry (per ray lane) and by any backend without Embree. Templated on the
// precision (float, or double for a reference). No allocation, no virtual calls, no exceptions.
//
// The cylinder runs from `base` to `top` (axis = top − base, non-zero) with `radius` > 0. Capped,
// it is the solid  {infinite cylinder} ∩ {slab between the two cap planes}, and a ray's hits are
// the ends of the intersection of the two parameter intervals, exactly as the slab method does
// for a box: the entry is whichever interval starts last, the exit whichever ends first. In exact
// arithmetic this is the same as "side roots within the axial range, cap-plane hits within the
// radius", but deciding both from the same two intervals keeps the side and the caps consistent
// at the rims: a ray can neither slip between them nor be counted by both.
// Open (no caps), it is the tube alone: each root of the infinite cylinder is kept when it lies in
// the slab's interval.
//
// Boundary decisions (the solid is closed):
//  - A ray parallel to the axis (its projection off the axis is zero, or within that
//    projection's own rounding error: |d⊥| below about 1e-5·|d| in float, 2e-14·|d| in double)
//    has no side root; it is inside the infinite cylinder for all t when its distance to the axis
//    is ≤ radius, so a capped cylinder reports the two cap hits and an open tube nothing.
//  - When the side's quadratic is too ill-conditioned to decide (near that threshold its error
//    bounds swamp its roots, so it can claim a miss or a graze at the origin), a capped cylinder
//    falls back on the caps: if the ray's points on both cap planes are inside the radius by more
//    than their error, the segment between them is inside the (convex) infinite cylinder, whose
//    interval is then (−∞, ∞). A ray that clearly passes through both caps is never a miss.
//  - A ray parallel to the cap planes (its axial component zero or within its own rounding error)
//    has no cap hit (the error is that of d·ŵ itself, γ₁₀·Σ|dᵢ||ŵᵢ|, not a multiple of |d|: an
//    object-space ray of a non-uniformly scaled shape can have a small axial component next to
//    a huge one across the axis); it is inside the slab for all t when its axial coordinate is in
//    [0, |axis|] (a ray lying in a cap's plane counts as inside, and meets the side at the rim).
//  - A tangent ray returns the double root twice, as intersectSphere does.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "float_error.h"
#include "quadratic_form.h"

namespace rt {

// Which part of the cylinder a hit lies on.
inline constexpr uint8_t kCylinderSide = 0;
inline constexpr uint8_t kCylinderBaseCap = 1;
inline constexpr uint8_t kCylinderTopCap = 2;

template <class T>
struct CylinderHits {
  int count = 0;  // hits in the accepted interval, in increasing order (at most 2 are ever filled)
  T t[4] = {0, 0, 0, 0};
  uint8_t part[4] = {0, 0, 0, 0};  // kCylinderSide, kCylinderBaseCap or kCylinderTopCap
};

namespace cylinder_detail {

// |x| + |y| + |z|: an upper bound on the Euclidean length that costs no square root.
template <class T>
T norm1(const glm::vec<3, T>& v) {
  return std::abs(v.x) + std::abs(v.y) + std::abs(v.z);
}

// A unit vector perpendicular to the unit vector w.
template <class T>
glm::vec<3, T> perpendicular(const glm::vec<3, T>& w) {
  const glm::vec<3, T> aw = glm::abs(w);
  const glm::vec<3, T> e = (aw.x <= aw.y && aw.x <= aw.z) ? glm::vec<3, T>(1, 0, 0)
                           : (aw.y <= aw.z)               ? glm::vec<3, T>(0, 1, 0)
                                                          : glm::vec<3, T>(0, 0, 1);
  return glm::normalize(glm::cross(w, e));
}

// A candidate hit: parameter, bound on its error, part.
template <class T>
struct Candidate {
  T t;
  T error;
  uint8_t part;
};

template <class T>
void accept(CylinderHits<T>& hits, const Candidate<T>& c, T tMin, T tMax) {
  if (c.t > tMin && c.t > c.error && c.t < tMax) {
    hits.t[hits.count] = c.t;
    hits.part[hits.count] = c.part;
    ++hits.count;
  }
}

}  // namespace cylinder_detail

// Hits of o + t·d with the cylinder, t in (tMin, tMax), in increasing order. A hit within its own
// error bound of 0 is rejected, so a ray spawned from the cylinder (origin offset by the hit
// point's error bound) never re-hits it.
//
// Side: the infinite cylinder's quadratic in the plane perpendicular to the axis, from the
// projections f⊥, d⊥ of o − (nearer end point) and d, by the cancellation-free form of
// intersectSphere (discriminant from the closest-approach vector, roots q/a and c/q).
// Error bounds (u = unit roundoff, n₁ = |x|+|y|+|z|; first order, each divided by 1 − ρ for a
// relative error ρ ≤ 1/2, hence the factors 2 and 4/3):
//   unit axis ŵ: δŵᵢ ≤ γ₆|ŵᵢ|;  axial coordinate s = g·ŵ: δs ≤ γ₁₀·n₁(g);
//   axial component d·ŵ: δ ≤ γ₁₀·Σ|dᵢ||ŵᵢ|;
//   projection f⊥ = g − s·ŵ: an error δs along ŵ, plus at most γ₂(n₁(g) + n₁(f⊥)) + γ₈|s| in any
//   direction (rounding of g and of the projection, and s times the axis's error); d⊥ alike.
// The exact f⊥, d⊥ and closest-approach vector l are perpendicular to the exact axis, and l also
// to d⊥, so the error along ŵ, and that of b/a (which moves l along d⊥), change the dot products
// below only at second order (or through ŵ's own error). Then a = d⊥·d⊥, b = −f⊥·d⊥,
// c = f⊥·f⊥ − r², l and the discriminant carry their inputs' errors forward,
// q = b + sign(b)·√disc gets δq ≤ δb + δ√disc, and the roots t = c/q, q/a get
// δt ≤ 2(δc/|q| + |t|·δq/|q|) and 2|t|(δq/|q| + δa/a). When |q| is within twice its error both
// roots are within their error of 0: the ray grazes the side at its origin, and this counts as a
// miss unless the caps decide (see the boundary decisions above; likewise for a negative
// discriminant). Cap planes: t = −s/(d·ŵ), δt ≤ 4/3·(δs/|d·ŵ| + |t|·δ(d·ŵ)/|d·ŵ|) + u|t|.
// In float these bounds keep hits closer than about 1e-5 of the cylinder's size (and of the
// origin's distance from it) from being reported, the price of never accepting one behind.
//
// QuadraticForm::Naive solves the side's quadratic by the textbook formula instead, on the same
// projections: b = 2 f⊥·d⊥, disc = b² − 4ac, t = (−b ∓ √disc)/2a (see intersectSphereNaive for why
// it loses accuracy far from the axis). Its error bounds start from the same δa, δc and
// δb = 2·δ(f⊥·d⊥) as above, then: δ(b²) ≤ δb(2|b| + δb) + u·b², δ(4ac) ≤ 4(a·δc + |c|·δa + δa·δc)
// + u·4a|c|, δdisc ≤ δ(b²) + δ(4ac) + u·|disc|, δ√disc ≤ min(√δdisc, δdisc/√disc) + u·√disc,
// δn ≤ δb + δ√disc + u·|n| for n = −b ∓ √disc, and for t = n/2a, with ρ = δa/a ≤ 1/4,
// δt ≤ (δn/2a + |t|ρ)/(1 − ρ) ≤ 2(δn/2a + |t|ρ), plus u·|t|. When both roots are within their
// bounds of 0 the ray grazes the side at its origin: a miss, as in the stable form (and with the
// same fallback on the caps). The caps, the
// parallel cases and the interval logic are the stable form's.
namespace cylinder_detail {

// The slab between the cap planes, as the interval of t from slabIn to slabOut (infinite when the
// ray is parallel to the caps). False when the ray is parallel to them and outside the slab.
template <class T>
struct Slab {
  Candidate<T> in, out;
};

template <class T>
[[gnu::always_inline]] inline bool slabInterval(T sb, T st, T da, T daError, T nfb, T nft,
                                                Slab<T>& slab) {
  constexpr T inf = std::numeric_limits<T>::infinity();
  slab = {{-inf, T(0), kCylinderBaseCap}, {inf, T(0), kCylinderTopCap}};
  if (std::abs(da) > T(4) * daError) {
    const T rho = daError / std::abs(da) + gamma<T>(1);
    const T tb = -sb / da, tt = -st / da;
    const Candidate<T> atBase{
        tb, T(4) / T(3) * (gamma<T>(10) * nfb / std::abs(da) + std::abs(tb) * rho),
        kCylinderBaseCap};
    const Candidate<T> atTop{tt,
                             T(4) / T(3) * (gamma<T>(10) * nft / std::abs(da) + std::abs(tt) * rho),
                             kCylinderTopCap};
    slab.in = da > T(0) ? atBase : atTop;
    slab.out = da > T(0) ? atTop : atBase;
    return true;
  }
  return sb >= T(0) && st <= T(0);  // parallel to the caps: inside the slab for every t, or never
}

// The side's quadratic in the plane perpendicular to the axis: the projections f⊥, d⊥ with their
// error bounds (*Along along ŵ, *Perp in any direction, *Tot in all; *First the part that can
// change a product with an exact perpendicular vector at first order), a = d⊥·d⊥, c = f⊥·f⊥ − r².
template <class T>
struct SideQuadratic {
  glm::vec<3, T> fp, dp;
  T fpN, dpN, fpTot, dpTot, fpFirst, dpFirst;
  T r2, a, aError, c, cError;
};

template <class T>
[[gnu::always_inline]] inline SideQuadratic<T> sideQuadratic(const glm::vec<3, T>& g, T s, T ng,
                                                             const glm::vec<3, T>& d, T nd, T da,
                                                             T daError, const glm::vec<3, T>& w,
                                                             T radius) {
  SideQuadratic<T> q;
  q.fp = g - s * w;
  q.dp = d - da * w;
  q.fpN = norm1(q.fp);
  q.dpN = norm1(q.dp);
  const T fpAlong = gamma<T>(10) * ng, dpAlong = daError;
  const T fpPerp = gamma<T>(2) * (ng + q.fpN) + gamma<T>(8) * std::abs(s);
  const T dpPerp = gamma<T>(2) * (nd + q.dpN) + gamma<T>(8) * std::abs(da);
  q.fpTot = fpPerp + fpAlong;
  q.dpTot = dpPerp + dpAlong;
  q.fpFirst = fpPerp + gamma<T>(6) * fpAlong;
  q.dpFirst = dpPerp + gamma<T>(6) * dpAlong;
  q.r2 = radius * radius;
  const T ff = glm::dot(q.fp, q.fp);
  q.c = ff - q.r2;
  q.cError = gamma<T>(5) * (ff + q.r2) + T(2) * (q.fpN + q.fpTot) * q.fpFirst + q.fpTot * q.fpTot;
  q.a = glm::dot(q.dp, q.dp);
  q.aError = gamma<T>(3) * q.a + T(2) * (q.dpN + q.dpTot) * q.dpFirst + q.dpTot * q.dpTot;
  return q;
}

// The side's two roots, in increasing t, or `undecided` when the quadratic cannot tell (a miss of
// the infinite cylinder, a graze at the origin, or too ill-conditioned). Requires a > 4·δa.
template <class T>
struct SideRoots {
  bool undecided = true;
  Candidate<T> in, out;
};

// The error of √disc from disc's: min(√δ, δ/√disc), plus √'s own rounding.
template <class T>
[[gnu::always_inline]] inline T rootError(T root, T discError) {
  return (root > T(0) ? std::min(std::sqrt(discError), discError / root) : std::sqrt(discError)) +
         gamma<T>(1) * root;
}

// QuadraticForm::Naive: the textbook formula on the same projections.
template <class T>
[[gnu::always_inline]] inline SideRoots<T> naiveRoots(const SideQuadratic<T>& q) {
  SideRoots<T> roots;
  const T rhoA = q.aError / q.a;  // ≤ 1/4
  const T b = T(2) * glm::dot(q.fp, q.dp);
  const T bError = T(2) * (gamma<T>(3) * q.fpN * q.dpN + (q.fpN + q.fpTot) * q.dpFirst +
                           (q.dpN + q.dpTot) * q.fpFirst + q.fpTot * q.dpTot);
  const T b2 = b * b;
  const T ac4 = T(4) * q.a * q.c;
  const T disc = b2 - ac4;
  const T discError = bError * (T(2) * std::abs(b) + bError) +
                      T(4) * (q.a * q.cError + std::abs(q.c) * q.aError + q.aError * q.cError) +
                      gamma<T>(1) * (b2 + std::abs(ac4) + disc);
  // misses the infinite cylinder, unless the caps show otherwise
  if (!(disc >= T(0))) return roots;
  const T root = std::sqrt(disc);
  const T rootErr = rootError(root, discError);
  const T twoA = T(2) * q.a;
  Candidate<T> r[2];
  const T n[2] = {-b - root, -b + root};  // a > 0: the roots n/2a in increasing order
  for (int i = 0; i < 2; ++i) {
    const T t = n[i] / twoA;
    const T nError = bError + rootErr + gamma<T>(1) * std::abs(n[i]);
    r[i] = {t, T(2) * (nError / twoA + std::abs(t) * rhoA) + gamma<T>(1) * std::abs(t),
            kCylinderSide};
  }
  // Grazing at the origin: both roots within their error of 0.
  if (!(std::abs(r[0].t) > r[0].error) && !(std::abs(r[1].t) > r[1].error)) return roots;
  return {false, r[0], r[1]};
}

// QuadraticForm::Stable: the discriminant from the closest-approach vector, roots q/a and c/q.
template <class T>
[[gnu::always_inline]] inline SideRoots<T> stableRoots(const SideQuadratic<T>& q) {
  SideRoots<T> roots;
  const T rhoA = q.aError / q.a;  // ≤ 1/4
  const T bHalf = -glm::dot(q.fp, q.dp);
  const T bError = gamma<T>(3) * q.fpN * q.dpN + (q.fpN + q.fpTot) * q.dpFirst +
                   (q.dpN + q.dpTot) * q.fpFirst + q.fpTot * q.dpTot;
  const T k = bHalf / q.a;
  const T kError = T(4) / T(3) * (bError / q.a + std::abs(k) * rhoA) + gamma<T>(1) * std::abs(k);
  const glm::vec<3, T> l = q.fp + k * q.dp;  // from the axis to the ray's point of closest approach
  const T lN = norm1(l);
  // lFirst bounds the part of l's error that changes |l|² at first order, lError all of it.
  const T lRound = gamma<T>(2) * (q.fpN + std::abs(k) * q.dpN);
  const T lFirst = q.fpFirst + std::abs(k) * q.dpFirst + kError * q.dpTot + lRound;
  const T lError = q.fpTot + std::abs(k) * q.dpTot + kError * (q.dpN + q.dpTot) + lRound;
  const T ll = glm::dot(l, l);
  const T h = q.r2 - ll;
  const T hError = gamma<T>(1) * q.r2 + gamma<T>(3) * ll + T(2) * (lN + lError) * lFirst +
                   lError * lError + gamma<T>(1) * std::abs(h);
  const T disc = q.a * h;  // a·(discriminant/4), no catastrophic b² − ac
  // misses the infinite cylinder, unless the caps show otherwise
  if (!(disc >= T(0))) return roots;
  const T discError = q.a * hError + q.aError * (std::abs(h) + hError) + gamma<T>(1) * disc;
  const T root = std::sqrt(disc);
  const T rootErr = rootError(root, discError);
  const T qq = bHalf + std::copysign(root, bHalf);
  const T qError = bError + rootErr + gamma<T>(1) * std::abs(qq);
  // grazing at the origin, or too ill-conditioned
  if (!(std::abs(qq) > T(2) * qError)) return roots;
  const T rhoQ = qError / std::abs(qq);  // < 1/2
  const T t0 = q.c / qq, t1 = qq / q.a;
  Candidate<T> r0{
      t0, T(2) * (q.cError / std::abs(qq) + std::abs(t0) * rhoQ) + gamma<T>(1) * std::abs(t0),
      kCylinderSide};
  Candidate<T> r1{t1, T(2) * std::abs(t1) * (rhoQ + rhoA) + gamma<T>(1) * std::abs(t1),
                  kCylinderSide};
  if (r0.t > r1.t) std::swap(r0, r1);
  return {false, r0, r1};
}

// When the side cannot decide: the infinite cylinder is convex, so when the ray's points on both
// cap planes are inside the radius by more than their error, the whole slab segment is inside it,
// the side's roots lie outside that segment, and the caps decide (the infinite cylinder's interval
// is taken as (−∞, ∞)). A ray (nearly) parallel to the axis is also inside for all t when its
// origin is within the radius (c ≤ 0, the rule for an exactly parallel ray). Anything else misses:
// a ray grazing the side at its origin, or one that misses the infinite cylinder.
template <class T>
[[gnu::always_inline]] inline bool insideWhenUndecided(const SideQuadratic<T>& q,
                                                       const Slab<T>& slab, bool caps) {
  constexpr T inf = std::numeric_limits<T>::infinity();
  auto clearlyInside = [&](const Candidate<T>& at) {
    const T t = at.t, at1 = std::abs(t);
    const glm::vec<3, T> p = q.fp + t * q.dp;
    const T pN = norm1(p);
    const T pError = q.fpTot + at1 * q.dpTot + at.error * (q.dpN + q.dpTot) +
                     gamma<T>(2) * (q.fpN + at1 * q.dpN);
    const T pp = glm::dot(p, p);
    const T ppError = gamma<T>(3) * pp + T(2) * (pN + pError) * pError + pError * pError;
    return pp + ppError + gamma<T>(1) * q.r2 < q.r2;
  };
  const bool capsDecide = caps && std::abs(slab.in.t) < inf && std::abs(slab.out.t) < inf &&
                          clearlyInside(slab.in) && clearlyInside(slab.out);
  const bool parallel = !(q.a > T(4) * q.aError);
  return capsDecide || (parallel && q.c <= T(0));
}

// The hits from the slab's and the infinite cylinder's intervals, as described above.
template <class T>
CylinderHits<T> intervalHits(const glm::vec<3, T>& o, const glm::vec<3, T>& d,
                             const glm::vec<3, T>& base, const glm::vec<3, T>& top, T radius,
                             bool caps, T tMin, T tMax, QuadraticForm form) {
  using V = glm::vec<3, T>;
  constexpr T inf = std::numeric_limits<T>::infinity();
  CylinderHits<T> result;

  const V axis = top - base;
  const T length = std::sqrt(glm::dot(axis, axis));
  // degenerate or overflowing
  if (!(length > T(0) && length < inf) || !(radius > T(0))) return result;
  const V w = axis / length;
  const T nd = norm1(d);
  if (!(nd > T(0))) return result;
  const V aw = glm::abs(w);

  // Axial coordinates of the origin relative to the two cap planes (≥ 0 and ≤ 0 inside).
  const V fb = o - base, ft = o - top;
  const T sb = glm::dot(fb, w), st = glm::dot(ft, w);
  const T da = glm::dot(d, w);
  const T nfb = norm1(fb), nft = norm1(ft);
  // δ(d·ŵ) ≤ γ₁₀·Σ|dᵢ||ŵᵢ|: the axial component's own error (ŵ's componentwise error and the
  // dot product's rounding), not the whole direction's norm, which under strongly non-uniform
  // components (an object-space ray of a non-uniformly scaled shape) would call real cap
  // crossings parallel.
  const T daError = gamma<T>(10) * glm::dot(glm::abs(d), aw);
  Slab<T> slab;
  if (!slabInterval(sb, st, da, daError, nfb, nft, slab)) return result;

  // The infinite cylinder's interval, from the projections relative to the nearer end point
  // (smaller coordinates, smaller rounding error).
  const bool fromTop = nft < nfb;
  const SideQuadratic<T> q = sideQuadratic(fromTop ? ft : fb, fromTop ? st : sb,
                                           fromTop ? nft : nfb, d, nd, da, daError, w, radius);
  SideRoots<T> side;
  side.in = {-inf, T(0), kCylinderSide};
  side.out = {inf, T(0), kCylinderSide};
  if (q.a > T(4) * q.aError) {  // else parallel to the axis, or within d⊥'s rounding error of it
    const SideRoots<T> r = form == QuadraticForm::Naive ? naiveRoots(q) : stableRoots(q);
    if (!r.undecided) side = r;
  }
  if (side.undecided && !insideWhenUndecided(q, slab, caps)) return result;

  if (caps) {
    const Candidate<T>& entry = slab.in.t > side.in.t ? slab.in : side.in;
    const Candidate<T>& exit = slab.out.t < side.out.t ? slab.out : side.out;
    if (!(entry.t <= exit.t)) return result;
    accept(result, entry, tMin, tMax);
    accept(result, exit, tMin, tMax);
  } else if (!side.undecided) {
    for (const Candidate<T>& r : {side.in, side.out})
      if (r.t >= slab.in.t && r.t <= slab.out.t) accept(result, r, tMin, tMax);
  }
  return result;
}

// The one crossing of a ray whose origin is strictly inside the capped cylinder, or none when it
// lies outside (tMin, tMax), the origin is not strictly inside, or the crossing may be the surface
// the ray has just left. Decided in the wider precision W, with A = top − base and g = o − base
// (each component rounded once, δ ≤ u|·|): the axial coordinate times |A| is s = g·A,
// δs ≤ γ₅·Σ|gᵢ||Aᵢ|, and |A|² errs by γ₅|A|²; the distance to the axis times |A| is |m| for
// m = g × A, whose components err by γ₄ times the sums of their two products' magnitudes, so |m|²
// errs by at most γ₁₂·2|g|²|A|², and c = |m|² − r²|A|² by γ₃₂(|g|²|A|² + r²|A|²) with every
// rounding counted. Strictly inside: δs < s < |A|² − its error − δs, and c below minus its bound;
// an origin moved inside by offsetRayOrigin is inside by an ULP of float, far beyond these bounds.
// The exit is the first crossing ahead of the side, |m + t·(d × A)|² = r²|A|² (its discriminant
// b'² − a·c a sum of two non-negative terms inside), and of the cap planes, s + t·(d·A) = |A|² or
// 0. Only the side's far root is returned: a side exit heading into the cylinder
// (b' ≥ −γ₈·Σ(|oᵢ| + |baseᵢ|)|dᵢ|·|A|², within T's rounding of tangent or beyond), (b' + √disc)/a,
// when it comes before the cap plane ahead. A side exit heading out (the near root) and a cap exit
// are the origin's own distance from a surface, which intervalHits decides, so that a ray from an
// origin on the surface is not given back the surface it leaves.
template <class T>
struct InsideCylinder {
  glm::vec<3, WiderFloat<T>> g, m;
  WiderFloat<T> l2, s, gg, c;
};

template <class T>
bool strictlyInside(const glm::vec<3, T>& o, const glm::vec<3, T>& base, const glm::vec<3, T>& top,
                    T radius, InsideCylinder<T>& in) {
  using W = WiderFloat<T>;
  using V = glm::vec<3, W>;
  const V A = V(top) - V(base);
  in.g = V(o) - V(base);
  in.l2 = glm::dot(A, A);
  in.s = glm::dot(in.g, A);
  const W sError = gamma<W>(5) * glm::dot(glm::abs(in.g), glm::abs(A));
  if (!(in.s > sError && in.s < in.l2 - gamma<W>(5) * in.l2 - sError)) return false;
  in.m = glm::cross(in.g, A);
  in.gg = glm::dot(in.g, in.g);
  const W r2l2 = W(radius) * W(radius) * in.l2;
  in.c = glm::dot(in.m, in.m) - r2l2;
  return in.c < -gamma<W>(32) * (in.gg * in.l2 + r2l2);
}

// The side's exit from inside, or infinity when it may be the surface the ray leaves (or the ray
// runs along the axis).
template <class T>
WiderFloat<T> sideExit(const InsideCylinder<T>& in, const glm::vec<3, WiderFloat<T>>& n,
                       WiderFloat<T> headingTolerance, T radius) {
  using W = WiderFloat<T>;
  const W a = glm::dot(n, n);
  const W bHalf = -glm::dot(in.m, n);
  const W nearBound = W(gamma<T>(32)) * (in.gg + W(radius) * W(radius)) * in.l2;
  const bool heading = bHalf >= -headingTolerance;
  (void)nearBound;  // a ray heading out is left to intervalHits, which decides its near root
  if (!(a > W(0)) || !heading) return std::numeric_limits<W>::infinity();
  const W root = std::sqrt(bHalf * bHalf - a * in.c);
  return bHalf >= W(0) ? (bHalf + root) / a : in.c / (bHalf - root);
}

template <class T>
CylinderHits<T> exitFromInside(const glm::vec<3, T>& o, const glm::vec<3, T>& d,
                               const glm::vec<3, T>& base, const glm::vec<3, T>& top, T radius,
                               T tMin, T tMax) {
  using W = WiderFloat<T>;
  using V = glm::vec<3, W>;
  constexpr W inf = std::numeric_limits<W>::infinity();
  CylinderHits<T> result;
  InsideCylinder<T> in;
  if (!strictlyInside(o, base, top, radius, in)) return result;
  const V dw(d), A = V(top) - V(base);
  const W headingTolerance =
      W(gamma<T>(8)) * glm::dot(glm::abs(V(o)) + glm::abs(V(base)), glm::abs(dw)) * in.l2;
  const W tSide = sideExit(in, glm::cross(dw, A), headingTolerance, radius);
  const W da = glm::dot(dw, A);
  // the axial distance to the cap plane ahead, times |A|
  const W ahead = da > W(0) ? in.l2 - in.s : in.s;
  const W tCap = da != W(0) ? ahead / std::abs(da) : inf;
  // Only the side's far root is rescued: a cap exit, like the side's near root, is the origin's
  // own distance from a surface, which intervalHits decides.
  if (!(tSide < tCap)) return result;
  const W t = tSide;
  const T tT = T(t);
  if (!(t < inf) || !(tT > tMin && tT < tMax)) return result;
  result.t[0] = tT;
  result.part[0] = kCylinderSide;
  result.count = 1;
  return result;
}

}  // namespace cylinder_detail

// Hits of o + t·d with the cylinder (cylinder_detail::intervalHits). Where that finds nothing for
// a ray whose origin is strictly inside a capped cylinder, the ray's exit is found by
// cylinder_detail::exitFromInside: a shadow ray leaving the inside nearly
// tangentially to the side (its quadratic too ill-conditioned to decide) still meets the surface
// it has to cross. An open tube is not closed, so it gets no such rescue; nor does
// QuadraticForm::Naive, which stays the textbook formula, for comparison.
template <class T>
CylinderHits<T> intersectCylinder(const glm::vec<3, T>& o, const glm::vec<3, T>& d,
                                  const glm::vec<3, T>& base, const glm::vec<3, T>& top, T radius,
                                  bool caps, T tMin, T tMax,
                                  QuadraticForm form = QuadraticForm::Stable) {
  const CylinderHits<T> hits =
      cylinder_detail::intervalHits(o, d, base, top, radius, caps, tMin, tMax, form);
  if (hits.count > 0 || !caps || form == QuadraticForm::Naive) return hits;
  return cylinder_detail::exitFromInside(o, d, base, top, radius, tMin, tMax);
}

// Outward unit normal at a point p on the cylinder: radial on the side, −ŵ on the base cap and +ŵ
// on the top cap (ŵ the unit axis). A side point on the axis itself gets an arbitrary radial
// direction.
template <class T>
glm::vec<3, T> cylinderNormal(const glm::vec<3, T>& p, const glm::vec<3, T>& base,
                              const glm::vec<3, T>& top, T radius, uint8_t part) {
  (void)radius;
  using V = glm::vec<3, T>;
  const V w = glm::normalize(top - base);
  if (part == kCylinderBaseCap) return -w;
  if (part == kCylinderTopCap) return w;
  const V gb = p - base, gt = p - top;
  const V g = cylinder_detail::norm1(gt) < cylinder_detail::norm1(gb) ? gt : gb;
  const V radial = g - glm::dot(g, w) * w;
  const T len = glm::length(radial);
  return len > T(0) ? radial / len : cylinder_detail::perpendicular(w);
}

// Moves a computed hit point back onto the part it was found on: on the side, its distance to the
// axis is set to radius (its axial coordinate clamped to the cylinder's length); on a cap, its
// axial coordinate is set to the cap's (exactly so for an axis-aligned cylinder) and a point past
// the rim is pulled onto it. The result is as exact as the projection's own few roundings, so a
// caller can bound the hit point's error by the rounding of these coordinates.
template <class T>
glm::vec<3, T> projectOntoCylinder(const glm::vec<3, T>& p, const glm::vec<3, T>& base,
                                   const glm::vec<3, T>& top, T radius, uint8_t part) {
  using V = glm::vec<3, T>;
  const V axis = top - base;
  const T length = glm::length(axis);
  const V w = axis / length;
  if (part == kCylinderBaseCap || part == kCylinderTopCap) {
    const V& centre = part == kCylinderBaseCap ? base : top;
    const V g = p - centre;
    V radial = g - glm::dot(g, w) * w;
    const T len = glm::length(radial);
    if (len > radius) radial *= radius / len;
    return centre + radial;
  }
  const V gb = p - base, gt = p - top;
  const bool fromTop = cylinder_detail::norm1(gt) < cylinder_detail::norm1(gb);
  const V& end = fromTop ? top : base;
  const V g = fromTop ? gt : gb;
  const T axial = glm::dot(g, w);
  V radial = g - axial * w;
  const T len = glm::length(radial);
  const T s = fromTop ? std::clamp(axial, -length, T(0)) : std::clamp(axial, T(0), length);
  radial = len > T(0) ? radial * (radius / len) : radius * cylinder_detail::perpendicular(w);
  return end + s * w + radial;
}

}  // namespace rt
