// Floating-point error bounds and the ray-origin offset that keeps spawned rays off their surface.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace rt {

// Higham's γ_n = n·u / (1 − n·u), u the unit roundoff of T: bounds n chained roundings.
template <class T>
constexpr T gamma(int n) {
  constexpr T u = std::numeric_limits<T>::epsilon() * T(0.5);
  return (T(n) * u) / (T(1) - T(n) * u);
}

// The next wider precision: double for float, long double for double. A test that must not err
// (is this origin inside that closed surface?) is decided there, where the rounding of float
// inputs is 2^29 times finer than the float work it checks.
template <class T>
using WiderFloat =
    std::conditional_t<(std::numeric_limits<T>::digits < std::numeric_limits<double>::digits),
                       double, long double>;

// Exact float values in double, and double rounded to float: out of line so that GCC 12's SLP
// vectoriser cannot drop a rounding to float that is widened back within one function.
[[gnu::noinline]] inline glm::dvec3 widen(const glm::vec3& v) {
  return glm::dvec3(double(v.x), double(v.y), double(v.z));
}
[[gnu::noinline]] inline glm::vec3 narrow(const glm::dvec3& v) {
  return glm::vec3(float(v.x), float(v.y), float(v.z));
}

inline float nextFloatUp(float v) {
  if (std::isinf(v) && v > 0.0f) return v;
  if (v == -0.0f) v = 0.0f;
  uint32_t bits = std::bit_cast<uint32_t>(v);
  bits = v >= 0.0f ? bits + 1 : bits - 1;
  return std::bit_cast<float>(bits);
}

inline float nextFloatDown(float v) {
  if (std::isinf(v) && v < 0.0f) return v;
  if (v == 0.0f) v = -0.0f;
  uint32_t bits = std::bit_cast<uint32_t>(v);
  bits = v > 0.0f ? bits - 1 : bits + 1;
  return std::bit_cast<float>(bits);
}

// Moves p, whose error is bounded by pError per component, past that bound along the unit
// geometric normal n, to the side w points to, then one more ULP away from p (pbrt-v4's
// OffsetRayOrigin): a ray from the result cannot start behind the surface it leaves.
inline glm::vec3 offsetRayOrigin(const glm::vec3& p, const glm::vec3& pError, const glm::vec3& n,
                                 const glm::vec3& w) {
  const float d = glm::dot(glm::abs(n), pError);
  glm::vec3 offset = d * n;
  if (glm::dot(w, n) < 0.0f) offset = -offset;
  glm::vec3 po = p + offset;
  for (int i = 0; i < 3; ++i) {
    if (offset[i] > 0.0f)
      po[i] = nextFloatUp(po[i]);
    else if (offset[i] < 0.0f)
      po[i] = nextFloatDown(po[i]);
  }
  return po;
}

// The alternatives the stability suite compares against, not for everyday use.

// A fixed distance along the normal, to the side w points to: below one ULP of |p| from about
// 1e3 on (for ε = 1e-4), so at large coordinates it no longer moves the point at all.
inline glm::vec3 offsetRayOriginEpsilon(const glm::vec3& p, const glm::vec3& n, const glm::vec3& w,
                                        float epsilon) {
  return p + (glm::dot(w, n) < 0.0f ? -epsilon : epsilon) * n;
}

// Wächter and Binder's integer offset (Ray Tracing Gems ch. 6): 256 ULPs per component along the
// normal, a small fixed offset near the origin. At 1e5 it moves a point by about 2 units.
inline glm::vec3 offsetRayOriginUlp256(const glm::vec3& p, const glm::vec3& n, const glm::vec3& w) {
  constexpr float kOrigin = 1.0f / 32.0f, kFloatScale = 1.0f / 65536.0f, kIntScale = 256.0f;
  const glm::vec3 nn = glm::dot(w, n) < 0.0f ? -n : n;
  glm::vec3 out;
  for (int i = 0; i < 3; ++i) {
    const int32_t step = int32_t(kIntScale * nn[i]);
    const int32_t bits = std::bit_cast<int32_t>(p[i]);
    const float moved = std::bit_cast<float>(bits + (p[i] < 0.0f ? -step : step));
    out[i] = std::abs(p[i]) < kOrigin ? p[i] + kFloatScale * nn[i] : moved;
  }
  return out;
}

}  // namespace rt
