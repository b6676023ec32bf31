// directTerm (direct_light.h) for eight shading points and one light at once: lane by lane the same
// float operations in the same order (every target builds with -ffp-contract=off), the specular
// power by the scalar std::pow on each lane that needs one, so each lane's sum has the bits the
// scalar rule gives it (where a sum is NaN, from a NaN or infinite input, its sign may differ:
// x86 keeps the first operand's NaN, and the compiler may order an addition's operands either
// way). Points and samples come in as structure-of-arrays blocks.
#pragma once

#include <bit>
#include <cmath>

#include "direct_light.h"
#include "light_sample_lanes.h"

namespace rt {

// What direct light reads of eight shading points, one array of lanes per component.
struct DirectPointBlock {
  alignas(32) float ns[3][kFloatLanes];  // the shading normal, facing the viewer
  alignas(32) float toViewer[3][kFloatLanes];
  alignas(32) float kd[3][kFloatLanes];
  alignas(32) float ks[3][kFloatLanes];
  alignas(32) float shininess[kFloatLanes];
};

inline void setDirectPointLane(DirectPointBlock& block, int k, const glm::vec3& ns,
                               const glm::vec3& toViewer, const SurfaceMaterial& sm) {
  for (int c = 0; c < 3; ++c) {
    block.ns[c][k] = ns[c];
    block.toViewer[c][k] = toViewer[c];
    block.kd[c][k] = sm.kd[c];
    block.ks[c][k] = sm.ks[c];
  }
  block.shininess[k] = sm.shininess;
}

// Eight samples of one light, as the batch path keeps them from the light sampling through the
// shadow rays to the sum: the lanes with traced = 1 carry a traced sample, the others add nothing
// (a zeroed block has none).
struct DirectSampleBlock {
  alignas(32) float toLight[3][kFloatLanes];
  alignas(32) float attenuation[kFloatLanes];
  alignas(32) float intensity[3][kFloatLanes];
  alignas(32) float visibility[3][kFloatLanes];  // the shadow ray's transmittance, once traced
  alignas(32) float traced[kFloatLanes];
};

// Lane k from one light sample, its visibility left for the shadow ray.
inline void setDirectSampleLane(DirectSampleBlock& block, int k, const LightSample& s) {
  for (int c = 0; c < 3; ++c) {
    block.toLight[c][k] = s.toLight[c];
    block.intensity[c][k] = s.intensity[c];
  }
  block.attenuation[k] = s.attenuation;
  block.traced[k] = 1.0f;
}

// The lanes of `lit` (bit k: lane k) from a block sampleLightLanes filled.
inline void setDirectSampleLanes(DirectSampleBlock& block, const LightSampleBlock& samples,
                                 unsigned lit, const Color& intensity) {
  for (int k = 0; k < kFloatLanes; ++k) {
    if (!((lit >> k) & 1u)) continue;
    for (int c = 0; c < 3; ++c) {
      block.toLight[c][k] = samples.toLight[c][k];
      block.intensity[c][k] = intensity[c];
    }
    block.attenuation[k] = samples.attenuation[k];
    block.traced[k] = 1.0f;
  }
}

inline void setVisibilityLane(DirectSampleBlock& block, int k, const Color& visibility) {
  for (int c = 0; c < 3; ++c) block.visibility[c][k] = visibility[c];
}

namespace direct_lanes {

// The specular term's base on each lane, R·V (Phong) or N·H (Blinn), into base[k], and
// max(0, N·L) into lambert[k]; as bits, the lanes that add a term (a traced sample whose
// visibility is not black) and, of those, the ones whose specular term is base^shininess.
struct TermLanes {
  unsigned adding = 0, powered = 0;
};

// The lanes with a traced sample whose visibility is not black (directLight's !isBlack).
inline light_lanes::Mask addingLanes(const DirectSampleBlock& samples) {
  using light_lanes::load;
  return load(samples.traced) != 0.0f &&
         !(load(samples.visibility[0]) == 0.0f && load(samples.visibility[1]) == 0.0f &&
           load(samples.visibility[2]) == 0.0f);
}
inline TermLanes specularBases(const DirectPointBlock& points, const DirectSampleBlock& samples,
                               SpecularModel model, float base[kFloatLanes],
                               float lambert[kFloatLanes]) {
  using light_lanes::load, light_lanes::Lanes, light_lanes::Mask;
  const Lanes nx = load(points.ns[0]), ny = load(points.ns[1]), nz = load(points.ns[2]);
  const Lanes lx = load(samples.toLight[0]), ly = load(samples.toLight[1]),
              lz = load(samples.toLight[2]);
  const Lanes vx = load(points.toViewer[0]), vy = load(points.toViewer[1]),
              vz = load(points.toViewer[2]);
  // shade::lambert and the specular terms' test: N·L
  const Lanes nl = nx * lx + ny * ly + nz * lz;
  Lanes positive = 0.0f;
  where(0.0f < nl, positive) = nl;
  positive.copy_to(lambert, std::experimental::vector_aligned);
  const Mask front = !(nl <= 0.0f);
  Lanes b;
  Mask powered;
  if (model == SpecularModel::Phong) {
    // R = reflect(−L, N) = −L − 2(−L·N)·N
    const Lanes dx = -lx, dy = -ly, dz = -lz;
    const Lanes twice = 2.0f * (dx * nx + dy * ny + dz * nz);
    const Lanes rx = dx - twice * nx, ry = dy - twice * ny, rz = dz - twice * nz;
    b = rx * vx + ry * vy + rz * vz;
    powered = front && b > 0.0f;
  } else {
    const Lanes hx = lx + vx, hy = ly + vy, hz = lz + vz;
    const Lanes length = sqrt(hx * hx + hy * hy + hz * hz);
    b = nx * (hx / length) + ny * (hy / length) + nz * (hz / length);
    powered = front && !(length == 0.0f) && b > 0.0f;
  }
  b.copy_to(base, std::experimental::vector_aligned);
  const Mask adding = addingLanes(samples);
  return {laneBits(adding), laneBits(adding && powered)};
}

}  // namespace direct_lanes

// On the lanes with a traced sample whose visibility is not black, adds directTerm to
// radiance[c][k], as WhittedIntegrator::directLight adds it.
inline void addDirectLanes(const DirectPointBlock& points, const DirectSampleBlock& samples,
                           SpecularModel model, float radiance[3][kFloatLanes]) {
  using light_lanes::load, light_lanes::Lanes;
  alignas(32) float base[kFloatLanes], lambertTerm[kFloatLanes], specular[kFloatLanes] = {};
  const direct_lanes::TermLanes terms =
      direct_lanes::specularBases(points, samples, model, base, lambertTerm);
  if (terms.adding == 0) return;
  // No lanes live across the calls: they would be spilled around each one.
  for (unsigned bits = terms.powered; bits != 0; bits &= bits - 1) {
    const int k = std::countr_zero(bits);
    specular[k] = std::pow(base[k], points.shininess[k]);
  }
  const Lanes spec = load(specular), lambert = load(lambertTerm),
              attenuation = load(samples.attenuation);
  const light_lanes::Mask adding = direct_lanes::addingLanes(samples);
  for (int c = 0; c < 3; ++c) {
    const Lanes direct = load(samples.visibility[c]) * attenuation * load(samples.intensity[c]) *
                         (load(points.kd[c]) * lambert + load(points.ks[c]) * spec);
    Lanes sum = load(radiance[c]);
    where(adding, sum) = sum + direct;
    sum.copy_to(radiance[c], std::experimental::vector_aligned);
  }
}

}  // namespace rt
