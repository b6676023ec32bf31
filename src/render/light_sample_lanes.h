// sampleLight (light_sample.h) for eight shading points and one point or spot light at once, under
// the error-bound offset rule: lane by lane the same float operations in the same order (every
// target builds with -ffp-contract=off), so each lane's sample has the bits the scalar rule gives
// it. The points come in and the samples go out as structure-of-arrays blocks.
#pragma once

#include <bit>
#include <cstdint>
#include <limits>

#include <glm/vec3.hpp>

#include "float_lanes.h"
#include "light_sample.h"

namespace rt {

// What a light sample reads of eight shading points, one array of lanes per component.
struct ShadingPointBlock {
  alignas(32) float p[3][kFloatLanes];      // si.p
  alignas(32) float error[3][kFloatLanes];  // si.pError
  alignas(32) float ng[3][kFloatLanes];     // si.ng
  alignas(32) float ns[3][kFloatLanes];     // the shading normal, facing the viewer
};

// Lane k of `block` from one shading point.
inline void setPointLane(ShadingPointBlock& block, int k, const SurfaceInteraction& si,
                         const glm::vec3& ns) {
  for (int c = 0; c < 3; ++c) {
    block.p[c][k] = si.p[c];
    block.error[c][k] = si.pError[c];
    block.ng[c][k] = si.ng[c];
    block.ns[c][k] = ns[c];
  }
}

// A lane with no shading point: zeros, whose sample nobody reads.
inline void clearPointLane(ShadingPointBlock& block, int k) {
  for (int c = 0; c < 3; ++c)
    block.p[c][k] = block.error[c][k] = block.ng[c][k] = block.ns[c][k] = 0;
}

// Eight samples of one light: set on the lanes sampleLightLanes returns as lit.
struct LightSampleBlock {
  alignas(32) float toLight[3][kFloatLanes];
  alignas(32) float attenuation[kFloatLanes];
  alignas(32) float origin[3][kFloatLanes];    // the shadow ray's origin, off the surface
  alignas(32) float toTarget[3][kFloatLanes];  // the light's position less the origin
};

namespace light_lanes {

namespace stdx = std::experimental;
// Eight floats in the target's own vector and mask registers: fixed_size_simd keeps masks as bit
// sets, whose conversions cost more than the arithmetic here.
using Lanes = stdx::simd<float, stdx::simd_abi::deduce_t<float, kFloatLanes>>;
using Mask = Lanes::mask_type;
using BitLanes = stdx::rebind_simd_t<uint32_t, Lanes>;
using StepLanes = stdx::rebind_simd_t<int32_t, Lanes>;

inline Lanes load(const float* lanes) { return Lanes(lanes, stdx::vector_aligned); }

// v's bits plus `step` (±1 or 0), as an unsigned integer: what nextFloatUp/Down add.
inline Lanes stepBits(const Lanes& v, const Lanes& step) {
  const BitLanes bits =
      stdx::__proposed::simd_bit_cast<BitLanes>(v) +
      stdx::__proposed::simd_bit_cast<BitLanes>(stdx::static_simd_cast<StepLanes>(step));
  return stdx::__proposed::simd_bit_cast<Lanes>(bits);
}

// nextFloatUp (float_error.h) on each lane, NaN and infinities included. Zeros of either sign are
// set apart, not rewritten: libstdc++ 12 assigns a constant −0 under a mask as +0.
inline Lanes nextUp(const Lanes& v) {
  Lanes step = 1.0f;
  where(!(v >= 0.0f), step) = -1.0f;
  where(v == std::numeric_limits<float>::infinity(), step) = 0.0f;
  Lanes up = stepBits(v, step);
  where(v == 0.0f, up) = std::numeric_limits<float>::denorm_min();
  return up;
}

// nextFloatDown on each lane.
inline Lanes nextDown(const Lanes& v) {
  Lanes step = 1.0f;
  where(v > 0.0f, step) = -1.0f;
  where(v == -std::numeric_limits<float>::infinity(), step) = 0.0f;
  Lanes down = stepBits(v, step);
  where(v == 0.0f, down) = -std::numeric_limits<float>::denorm_min();
  return down;
}

// std::clamp(v, lo, hi) as libstdc++ computes it: min(max(v, lo), hi), NaN kept.
inline Lanes clamp(Lanes v, float lo, float hi) {
  where(v < lo, v) = lo;
  where(hi < v, v) = hi;
  return v;
}

}  // namespace light_lanes

// Which lanes of a block sampleLightLanes filled, as bits (lane k: bit k).
struct LitLanes {
  unsigned lit = 0;        // the light can contribute there: sampleLight returns true
  unsigned traceable = 0;  // of those, the segment origin → origin + toTarget is in range at t = 1
};

// The lanes of `points` that `point` lights (spot: `spot`'s cone), with their samples in `out`:
// sampleLight's toLight, attenuation and, under RayOffset::ErrorBound, its shadow ray's origin and
// target offset (the ray is rayToTarget(origin, toTarget)).
inline LitLanes sampleLightLanes(const PointLight& point, const SpotLight* spot,
                                 const ShadingPointBlock& points, LightSampleBlock& out) {
  using light_lanes::load, light_lanes::Lanes, light_lanes::Mask;
  const Lanes px = load(points.p[0]), py = load(points.p[1]), pz = load(points.p[2]);
  const Lanes ox = point.position.x - px, oy = point.position.y - py, oz = point.position.z - pz;
  const Lanes distance = sqrt(ox * ox + oy * oy + oz * oz);
  const Lanes lx = ox / distance, ly = oy / distance, lz = oz / distance;
  const Lanes nx = load(points.ns[0]), ny = load(points.ns[1]), nz = load(points.ns[2]);
  Mask lighting = !(distance == 0.0f) && !(nx * lx + ny * ly + nz * lz <= 0.0f);
  // pointLightAttenuation
  const glm::vec3& abc = point.attenuation;
  const Lanes denominator = abc.x + abc.y * distance + abc.z * distance * distance;
  Lanes attenuation = 1.0f / denominator;
  if (point.clampNear) where(denominator <= 1.0f, attenuation) = 1.0f;
  if (point.range > 0.0f) {
    const Lanes r = distance / point.range;
    attenuation *= light_lanes::clamp(1.0f - (r * r) * (r * r), 0.0f, 1.0f);
  }
  if (spot) {
    const glm::vec3& axis = spot->direction;
    const Lanes cosTheta = axis.x * -lx + axis.y * -ly + axis.z * -lz;
    const Lanes ramp = light_lanes::clamp(
        (cosTheta - spot->cosOuter) / std::max(0.001f, spot->cosInner - spot->cosOuter), 0.0f,
        1.0f);
    attenuation *= ramp * ramp;
  }
  lighting = lighting && !(attenuation == 0.0f);
  // offsetRayOrigin(si.p, si.pError, si.ng, toLight)
  const Lanes gx = load(points.ng[0]), gy = load(points.ng[1]), gz = load(points.ng[2]);
  const Lanes d = glmAbsLanes(gx) * load(points.error[0]) +
                  glmAbsLanes(gy) * load(points.error[1]) + glmAbsLanes(gz) * load(points.error[2]);
  const Mask behind = lx * gx + ly * gy + lz * gz < 0.0f;
  const Lanes p[3] = {px, py, pz}, g[3] = {gx, gy, gz}, l[3] = {lx, ly, lz};
  // isTraceable on the bits: every component's magnitude within range, the direction not zero
  using light_lanes::BitLanes;
  const auto magnitude = [](const Lanes& x) {
    return std::experimental::__proposed::simd_bit_cast<BitLanes>(x) & 0x7fffffffu;
  };
  BitLanes largest = 0, direction = 0;
  for (int c = 0; c < 3; ++c) {
    Lanes offset = d * g[c];
    where(behind, offset) = -offset;
    Lanes origin = p[c] + offset;
    const Lanes moved = origin;
    where(offset > 0.0f, origin) = light_lanes::nextUp(moved);
    where(offset < 0.0f, origin) = light_lanes::nextDown(moved);
    const Lanes toTarget = point.position[c] - origin;
    origin.copy_to(out.origin[c], std::experimental::vector_aligned);
    toTarget.copy_to(out.toTarget[c], std::experimental::vector_aligned);
    l[c].copy_to(out.toLight[c], std::experimental::vector_aligned);
    largest = max(largest, max(magnitude(origin), magnitude(toTarget)));
    direction |= magnitude(toTarget);
  }
  attenuation.copy_to(out.attenuation, std::experimental::vector_aligned);
  const unsigned lit = laneBits(lighting);
  return {lit,
          lit & laneBits(largest <= std::bit_cast<uint32_t>(kMaxRayComponent) && direction != 0u)};
}

// The shadow ray of lane k of a block sampleLightLanes lit; `traceable`: its bit in
// LitLanes::traceable.
inline Ray shadowRayLane(const LightSampleBlock& block, int k, bool traceable) {
  const glm::vec3 origin(block.origin[0][k], block.origin[1][k], block.origin[2][k]),
      toTarget(block.toTarget[0][k], block.toTarget[1][k], block.toTarget[2][k]);
  return traceable ? Ray{origin, toTarget, 1.0f} : rayToTarget(origin, toTarget);
}

// Lane k of a block sampleLightLanes lit, as sampleLight sets it.
inline void lightSampleLane(const LightSampleBlock& block, int k, bool traceable,
                            const Color& intensity, LightSample& s) {
  s.toLight = glm::vec3(block.toLight[0][k], block.toLight[1][k], block.toLight[2][k]);
  s.attenuation = block.attenuation[k];
  s.shadowRay = shadowRayLane(block, k, traceable);
  s.intensity = intensity;
}

}  // namespace rt
