// The Whitted integrator's batch path: a batch of camera rays (a tile's) is shaded one depth at a
// time. Every hit of a depth is shaded, its shadow rays traced as one batch per light, and its
// reflected and refracted rays wait for the next depth's batch; once the last depth is traced, the
// radiance is summed up the trees from the deepest rays to the camera rays. Each sum takes the
// same terms in the same order as the depth-first recursion, so the image has the same bits. The
// stages that take several hits at once on SIMD lanes (sphere and triangle surfaces, sphere
// footprints, light samples, direct light) run the scalar routines' operations in their order on
// each lane.
#include <algorithm>
#include <array>
#include <bit>
#include <memory>
#include <vector>

#include "direct_light_lanes.h"
#include "integrator.h"
#include "integrator_parts.h"
#include "interior_absorption.h"
#include "light_sample_lanes.h"

namespace rt {

namespace {

// A ray of the tree once shaded, kept until its parent sums its children.
struct ShadedRay {
  Color radiance;    // emission, ambient and lights; its children's terms are added to it
  Color absorption;  // Beer–Lambert's factor on what it brings back (1: none)
  Color weight;      // k_r or k_t: the parent's factor on it (camera rays: 1)
  uint32_t parent;   // its parent's index in the depth above
};

// Per-thread scratch, kept between batches so that a tile allocates nothing once warm.
template <class Point, class Sample, class Child>
struct WavefrontScratch {
  std::vector<std::vector<ShadedRay>> depths;  // every depth's shaded rays, kept for the sums
  // The rays of this depth and of the next one, and their parents' indices: fixed room, the
  // counts kept apart, so that children are written in place.
  std::vector<Child> waiting, next;
  std::vector<uint32_t> parents, nextParents;
  std::vector<Ray> rays;
  std::vector<Hit> hits;
  std::vector<Point> points;
  std::vector<Sample> samples;   // [block of eight hits * lights + light]
  std::vector<Color> direct;     // each hit's emission, ambient and light terms
  std::vector<uint32_t> traced;  // each hit's shadow rays
};

struct ShadingPointScratch {
  std::vector<HitRef> sphereHits;                    // the batch's hits on untransformed spheres
  std::vector<HitRef> triangleHits;                  // and on meshes placed by no instance
  std::vector<SphereFootprintRef> sphereFootprints;  // those whose footprint is needed
};

struct LightBatchScratch {
  std::vector<ShadingPointBlock> points;  // the batch's shading points, eight to a block
  std::vector<unsigned> lightable;        // per block: the lanes with a hit that takes light
  std::vector<Ray> shadowRays;
  std::vector<Color> transmitted;
  std::vector<size_t> owner;
};

}  // namespace

void WhittedIntegrator::traceLightBatches(std::span<const Hit> hits,
                                          std::span<const ShadingPoint> points,
                                          std::span<DirectSampleBlock> samples,
                                          bool coherent) const {
  thread_local LightBatchScratch scratch;
  const size_t n = hits.size(), lights = scene_.lights.size();
  const size_t blocks = (n + kFloatLanes - 1) / kFloatLanes;
  std::fill(samples.begin(), samples.end(), DirectSampleBlock{});
  // Point and spot lights sample eight points at a time under the error-bound offsets.
  const bool lanes = scene_.render.rayOffset == RayOffset::ErrorBound;
  if (lanes) {
    scratch.points.resize(blocks);
    scratch.lightable.assign(blocks, 0u);
    for (size_t i = 0; i < blocks * kFloatLanes; ++i) {
      ShadingPointBlock& block = scratch.points[i / kFloatLanes];
      const int k = int(i % kFloatLanes);
      // a point takes every light or none (ShadingPoint::lightCount)
      if (i < n && hits[i].found() && points[i].lightCount > 0) {
        setPointLane(block, k, points[i].si, points[i].ns);
        scratch.lightable[i / kFloatLanes] |= 1u << k;
      } else {
        clearPointLane(block, k);
      }
    }
  }
  for (size_t l = 0; l < lights; ++l) {
    scratch.shadowRays.clear();
    scratch.owner.clear();  // lane k of samples[j]: j * kFloatLanes + k
    const auto [point, spot] = pointOrSpot(scene_.lights[l]);
    if (lanes && point) {
      LightSampleBlock block;
      for (size_t b = 0; b < blocks; ++b) {
        if (scratch.lightable[b] == 0) continue;
        const LitLanes sampled = sampleLightLanes(*point, spot, scratch.points[b], block);
        const unsigned lit = sampled.lit & scratch.lightable[b];
        setDirectSampleLanes(samples[b * lights + l], block, lit, point->intensity);
        for (unsigned bits = lit; bits != 0; bits &= bits - 1) {
          const int k = std::countr_zero(bits);
          scratch.shadowRays.push_back(shadowRayLane(block, k, (sampled.traceable >> k) & 1u));
          scratch.owner.push_back((b * lights + l) * kFloatLanes + size_t(k));
        }
      }
    } else {
      LightSample s;
      for (size_t i = 0; i < n; ++i) {
        if (!hits[i].found() || !lightSample(points[i], l, s)) continue;
        const size_t b = i / kFloatLanes, k = i % kFloatLanes;
        setDirectSampleLane(samples[b * lights + l], int(k), s);
        scratch.shadowRays.push_back(s.shadowRay);
        scratch.owner.push_back((b * lights + l) * kFloatLanes + k);
      }
    }
    scratch.transmitted.resize(scratch.shadowRays.size());
    if (coherent)
      intersector_.transmittanceCoherent(scratch.shadowRays, scratch.transmitted);
    else
      intersector_.transmittanceBatch(scratch.shadowRays, scratch.transmitted);
    for (size_t j = 0; j < scratch.owner.size(); ++j) {
      const size_t slot = scratch.owner[j];
      setVisibilityLane(samples[slot / kFloatLanes], int(slot % kFloatLanes),
                        scratch.transmitted[j]);
    }
  }
}

void WhittedIntegrator::directLightBatch(std::span<const Hit> hits,
                                         std::span<const ShadingPoint> points,
                                         std::span<const DirectSampleBlock> samples,
                                         std::span<Color> radiance,
                                         std::span<uint32_t> traced) const {
  using light_lanes::load, light_lanes::Lanes;
  const WhittedSettings& settings = scene_.render;
  const size_t n = hits.size(), lights = scene_.lights.size();
  DirectPointBlock block{};
  alignas(32) float sum[3][kFloatLanes];
  for (size_t b = 0; b * kFloatLanes < n; ++b) {
    const size_t first = b * kFloatLanes, count = std::min(n - first, size_t(kFloatLanes));
    for (size_t k = 0; k < kFloatLanes; ++k) {
      // a lane without a hit has no traced sample, so adds nothing; its zeros are never read
      if (k >= count || !hits[first + k].found()) {
        for (int c = 0; c < 3; ++c) sum[c][k] = 0.0f;
        continue;
      }
      const ShadingPoint& p = points[first + k];
      setDirectPointLane(block, int(k), p.ns, p.toViewer, p.sm);
      const Color base = p.sm.ke + p.sm.ka * settings.ambient;
      for (int c = 0; c < 3; ++c) sum[c][k] = base[c];
    }
    Lanes tracedCount = 0.0f;  // each lane's traced samples: small integers, exact in float
    for (size_t l = 0; l < lights; ++l) {
      const DirectSampleBlock& lit = samples[b * lights + l];
      const Lanes tracedLanes = load(lit.traced);
      if (none_of(tracedLanes != 0.0f)) continue;
      tracedCount += tracedLanes;
      addDirectLanes(block, lit, settings.specularModel, sum);
    }
    for (size_t k = 0; k < count; ++k) {
      if (!hits[first + k].found()) continue;
      radiance[first + k] = Color(sum[0][k], sum[1][k], sum[2][k]);
      traced[first + k] = uint32_t(tracedCount[k]);
    }
  }
}

void WhittedIntegrator::shadingPoints(std::span<const ChildRay> rays, std::span<const Hit> hits,
                                      int depth, std::span<ShadingPoint> points) const {
  thread_local ShadingPointScratch scratch;
  prefetchTriangleRows(scene_, hits);
  // Hits on untransformed spheres and on meshes placed by no instance find their surface points
  // several at a time.
  scratch.sphereHits.clear();
  scratch.triangleHits.clear();
  for (size_t i = 0; i < hits.size(); ++i) {
    const HitRef ref{&rays[i].ray, &hits[i], &points[i].si};
    if (laneSphereHit(scene_, hits[i]))
      scratch.sphereHits.push_back(ref);
    else if (laneTriangleHit(hits[i]))
      scratch.triangleHits.push_back(ref);
  }
  prefetchTriangleVertices(scene_, hits);
  sphereInteractions(scene_, scratch.sphereHits);
  triangleInteractions(scene_, scratch.triangleHits);
  // Their footprints too; the other hits' one at a time.
  scratch.sphereFootprints.clear();
  for (size_t i = 0; i < hits.size(); ++i) {
    const ChildRay& c = rays[i];
    ShadingPoint& p = points[i];
    if (!hits[i].found() ||
        !shadingPointStart(c.ray, c.direction, hits[i],
                           c.hasDifferential ? &c.differential : nullptr, depth == 0, p,
                           laneSphereHit(scene_, hits[i]) || laneTriangleHit(hits[i])))
      continue;
    p.footprint = &p.surfaceDifferentials;  // filled below, read by shadingPointFinish
    if (laneSphereFootprint(scene_, hits[i], p.si))
      scratch.sphereFootprints.push_back({&hits[i], &p.si, &c.ray.origin, &p.d, &p.rayDifferential,
                                          needsCurvature(*p.m), &p.surfaceDifferentials});
    else
      surfaceDifferentials(scene_, hits[i], p.si, c.ray.origin, p.d, p.rayDifferential,
                           needsCurvature(*p.m), p.surfaceDifferentials);
  }
  sphereDifferentials(scene_, scratch.sphereFootprints);
  for (size_t i = 0; i < hits.size(); ++i) {
    if (!hits[i].found()) continue;
    shadingPointFinish(hits[i], points[i]);
  }
}

void WhittedIntegrator::shadeWavefront(std::span<const Ray> rays, std::span<const Hit> hits,
                                       std::span<Color> out, RayCounters& counters) const {
  if (rays.empty()) return;
  thread_local WavefrontScratch<ShadingPoint, DirectSampleBlock, ChildRay> w;
  const size_t lights = scene_.lights.size();
  // Room for every camera ray, and for the children of one more hit past the limit: they are
  // written in place, then kept or traced at once.
  const size_t room = std::max(rays.size(), kMaxWaitingRays + 2);
  for (auto* v : {&w.waiting, &w.next})
    if (v->size() < room) v->resize(room);
  for (auto* v : {&w.parents, &w.nextParents})
    if (v->size() < room) v->resize(room);
  // Depth 0: the camera rays, whose hits are known.
  const uint64_t share = cameraRayShare(scene_);
  for (size_t i = 0; i < rays.size(); ++i) {
    ChildRay& c = w.waiting[i];
    c.kind = RayRecord::Kind::Camera;
    c.ray = rays[i];
    c.direction = glm::dvec3(rays[i].direction);
    c.weight = c.pathWeight = Color(1.0f);
    c.share = share;
    c.hasDifferential = false;  // shadingPoint makes a camera ray's, where its hit needs one
    w.parents[i] = 0;
  }
  size_t n = rays.size(), depthCount = 0;  // rays in this depth's batch; depths shaded
  for (; n > 0; ++depthCount) {
    const int depth = int(depthCount);
    std::span<const Hit> found = hits;
    if (depth > 0) {
      w.rays.resize(n);
      w.hits.resize(n);
      for (size_t i = 0; i < n; ++i) w.rays[i] = w.waiting[i].ray;
      intersector_.intersectBatch(w.rays, w.hits);
      found = w.hits;
    }
    if (w.points.size() < n) w.points.resize(n);
    shadingPoints(std::span(w.waiting).first(n), found.first(n), depth,
                  std::span(w.points).first(n));
    w.samples.resize((n + kFloatLanes - 1) / kFloatLanes * lights);
    traceLightBatches(found, std::span(w.points).first(n), w.samples, depth == 0);
    w.direct.resize(n);
    w.traced.resize(n);
    directLightBatch(found, std::span(w.points).first(n), w.samples, w.direct, w.traced);

    if (w.depths.size() <= size_t(depth)) w.depths.emplace_back();
    std::vector<ShadedRay>& shaded = w.depths[size_t(depth)];
    shaded.resize(n);
    size_t waiting = 0;  // the next depth's rays so far
    for (size_t i = 0; i < n; ++i) {
      const ChildRay& c = w.waiting[i];
      ShadedRay& s = shaded[i];
      // in place: a copy from a temporary would wait on its stores
      std::construct_at(&s, scene_.render.background, Color(1.0f), c.weight, w.parents[i]);
      if (depth == 0) ++counters.camera;
      if (!found[i].found()) continue;
      const ShadingPoint& p = w.points[i];
      s.radiance = w.direct[i];
      counters.shadow += w.traced[i];
      // this ray and its shadow rays, from its share of the ray budget
      const uint64_t spent = 1 + uint64_t(w.traced[i]);
      ChildRay* children = w.next.data() + waiting;
      // neither k_r nor k_t (most hits): no child, as childRays would answer, without the call
      const size_t k = isBlack(p.sm.kr) && isBlack(p.sm.kt)
                           ? 0
                           : childRays(p, depth, c.pathWeight, c.share - spent, counters, children);
      const bool wait = waiting + k <= kMaxWaitingRays;
      for (size_t j = 0; j < k; ++j) {
        ChildRay& child = children[j];
        if (child.share == 0) {
          ++counters.cutByBudget;
        } else if (!wait) {
          s.radiance += followChild(child, depth, counters);
        } else {
          ++(child.kind == RayRecord::Kind::Reflection ? counters.reflection : counters.refraction);
          if (w.next.data() + waiting != &child) w.next[waiting] = child;
          w.nextParents[waiting++] = uint32_t(i);
        }
      }
      if (p.m->absorbs()) s.absorption = interiorAbsorption(*p.m, p.si.ng, p.d, c.ray, found[i].t);
    }
    std::swap(w.waiting, w.next);
    std::swap(w.parents, w.nextParents);
    n = waiting;
  }
  // The sums, deepest first: a ray's children are all added (reflected, then refracted) before
  // it is added to its parent.
  for (size_t depth = depthCount - 1; depth > 0; --depth) {
    std::vector<ShadedRay>& above = w.depths[depth - 1];
    for (const ShadedRay& s : w.depths[depth])
      above[s.parent].radiance += s.weight * (s.radiance * s.absorption);
  }
  for (size_t i = 0; i < rays.size(); ++i)
    out[i] = w.depths[0][i].radiance * w.depths[0][i].absorption;
}

}  // namespace rt
