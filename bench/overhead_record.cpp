// Records the rays of one render for rt_overhead_bench and checks them against a whole rt::render.
// Pixel by pixel through the integrator's ray log, in the renderer's tile and packet order.
#include "overhead_record.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <utility>

#include <tbb/global_control.h>

#include "camera.h"
#include "integrator.h"
#include "overhead.h"
#include "renderer.h"

namespace overhead {

namespace {

// Sees every query the integrator or the renderer makes and keeps the ray as passed, and for the
// coherent queries each call's batch. One thread only.
class RecordingIntersector final : public rt::Intersector {
 public:
  enum class Query : uint8_t { Closest, Transmittance };
  struct Call {
    Query query;
    bool coherent;
    rt::Ray ray;
    rt::Hit hit;         // the inner intersector's answer (Closest)
    rt::Color color{0};  // (Transmittance)
  };

  explicit RecordingIntersector(const rt::Intersector& inner) : inner_(inner) {}

  rt::IntersectorStats stats() const override { return inner_.stats(); }
  bool intersect(const rt::Ray& ray, rt::Hit& hit) const override {
    spans.push_back({false, false, uint32_t(calls.size()), 1});
    const bool found = inner_.intersect(ray, hit);
    calls.push_back({Query::Closest, false, ray, hit});
    return found;
  }
  void intersectCoherent(std::span<const rt::Ray> rays, std::span<rt::Hit> hits) const override {
    spans.push_back({false, true, uint32_t(calls.size()), uint32_t(rays.size())});
    inner_.intersectCoherent(rays, hits);
    for (size_t i = 0; i < rays.size(); ++i)
      calls.push_back({Query::Closest, true, rays[i], hits[i]});
  }
  rt::Color transmittance(const rt::Ray& ray) const override {
    spans.push_back({true, false, uint32_t(calls.size()), 1});
    const rt::Color c = inner_.transmittance(ray);
    calls.push_back({Query::Transmittance, false, ray, {}, c});
    return c;
  }
  void transmittanceCoherent(std::span<const rt::Ray> rays,
                             std::span<rt::Color> out) const override {
    shadowBatches.push_back(rays.size());
    spans.push_back({true, true, uint32_t(calls.size()), uint32_t(rays.size())});
    inner_.transmittanceCoherent(rays, out);
    for (size_t i = 0; i < rays.size(); ++i)
      calls.push_back({Query::Transmittance, true, rays[i], {}, out[i]});
  }

  void clear() const {
    calls.clear();
    shadowBatches.clear();
    spans.clear();
  }

  mutable std::vector<Call> calls;
  mutable std::vector<size_t> shadowBatches;  // the size of each transmittanceCoherent call
  mutable std::vector<ReplayCall> spans;      // each call, into `calls`

 private:
  const rt::Intersector& inner_;
};

using Q = RecordingIntersector::Query;

bool sameBits(const rt::Ray& a, const rt::Ray& b) {
  return std::memcmp(&a.origin, &b.origin, sizeof a.origin) == 0 &&
         std::memcmp(&a.direction, &b.direction, sizeof a.direction) == 0 &&
         std::memcmp(&a.tMax, &b.tMax, sizeof a.tMax) == 0;
}

// Rays as sortable keys: query, then the ray's bits.
using RayKey = std::array<uint32_t, 8>;
RayKey keyOf(Q q, const rt::Ray& r) {
  RayKey k{};
  k[0] = uint32_t(q);
  std::memcpy(&k[1], &r.origin, 12);
  std::memcpy(&k[4], &r.direction, 12);
  std::memcpy(&k[7], &r.tMax, 4);
  return k;
}

void addKeys(std::vector<RayKey>& keys, Q q, const std::vector<rt::Ray>& rays) {
  for (const rt::Ray& r : rays) keys.push_back(keyOf(q, r));
}

// "" when a and b hold the same rays (as multisets), else what differs.
std::string compareMultisets(std::vector<RayKey> a, std::vector<RayKey> b,
                             const std::string& what) {
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  if (a == b) return "";
  size_t common = 0;
  for (size_t i = 0, j = 0; i < a.size() && j < b.size();) {
    if (a[i] == b[j])
      ++common, ++i, ++j;
    else if (a[i] < b[j])
      ++i;
    else
      ++j;
  }
  return what + ": " + std::to_string(a.size() - common) + " of " + std::to_string(a.size()) +
         " recorded rays are not among the " + std::to_string(b.size()) + " rendered; ";
}

// Traces every pixel centre on one thread in the renderer's order (16×16 tiles, 4×4 blocks, rows),
// each block's camera rays as one coherent batch, each pixel through shadeCameraRay with the ray
// log set; checks the log against the calls the recorder saw and sorts the rays by kind.
class PixelRecorder {
 public:
  PixelRecorder(const rt::Scene& scene, const RecordingIntersector& recorder, RecordedRays& out,
                RecordingReport& report)
      : scene_(scene),
        recorder_(recorder),
        out_(out),
        report_(report),
        integrator_(scene, recorder),
        camera_(scene.camera, scene.image.width, scene.image.height),
        perLight_(scene.lights.size()) {}

  void recordImage() {
    const int width = scene_.image.width, height = scene_.image.height;
    integrator_.setRayLog(&log_);
    for (int ty = 0; ty < height; ty += kTileSide)
      for (int tx = 0; tx < width; tx += kTileSide) recordTile(tx, ty);
    integrator_.setRayLog(nullptr);
  }

  std::vector<rt::Ray> shadowFromCamera;  // in the log's order
  // into it, per tile and light (used if the render makes none)
  std::vector<Batch> tileLightBatches;

 private:
  void recordTile(int tx, int ty) {
    const int width = scene_.image.width, height = scene_.image.height;
    for (auto& l : perLight_) l.clear();
    for (int by = ty; by < std::min(ty + kTileSide, height); by += kBlockSide)
      for (int bx = tx; bx < std::min(tx + kTileSide, width); bx += kBlockSide) recordBlock(bx, by);
    for (const auto& l : perLight_) {
      if (l.empty()) continue;
      tileLightBatches.push_back({shadowFromCamera.size(), l.size()});
      shadowFromCamera.insert(shadowFromCamera.end(), l.begin(), l.end());
    }
  }

  // The block's camera rays as one coherent batch, as the renderer traces them, then each pixel.
  void recordBlock(int bx, int by) {
    const int width = scene_.image.width, height = scene_.image.height;
    std::vector<rt::Ray> block;
    std::vector<std::pair<int, int>> pixels;
    for (int y = by; y < std::min(by + kBlockSide, height); ++y)
      for (int x = bx; x < std::min(bx + kBlockSide, width); ++x) {
        block.push_back(camera_.ray(x + 0.5, y + 0.5));
        pixels.emplace_back(x, y);
      }
    std::vector<rt::Hit> hits(block.size());
    recorder_.intersectCoherent(block, hits);
    for (size_t p = 0; p < block.size(); ++p)
      recordPixel(block[p], hits[p], pixels[p].first, pixels[p].second);
  }

  void recordPixel(const rt::Ray& ray, const rt::Hit& hit, int x, int y) {
    const std::string where = "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ")";
    log_.clear();
    recorder_.clear();
    integrator_.shadeCameraRay(ray, hit, counters_);
    // The log's first ray is the camera ray; the others were traced while shading, in order.
    if (log_.empty() || log_[0].kind != rt::RayRecord::Kind::Camera ||
        !sameBits(rt::Ray{log_[0].origin, log_[0].direction, kInf}, ray))
      throw std::runtime_error(where + ": the log does not start with the camera ray");
    out_.camera.push_back(ray);
    if (log_.size() != recorder_.calls.size() + 1)
      throw std::runtime_error(where + ": the log holds " + std::to_string(log_.size() - 1) +
                               " secondary rays, the intersector saw " +
                               std::to_string(recorder_.calls.size()));
    for (size_t i = 1; i < log_.size(); ++i) {
      const rt::RayRecord& r = log_[i];
      const bool shadow = r.kind == rt::RayRecord::Kind::Shadow;
      // The log's t is the shadow ray's tMax; the other kinds are traced unbounded.
      const rt::Ray logged{r.origin, r.direction, shadow ? r.t : kInf};
      const auto& call = recorder_.calls[i - 1];
      if ((call.query == Q::Transmittance) != shadow || !sameBits(logged, call.ray))
        throw std::runtime_error(where + ", ray " + std::to_string(i) +
                                 ": the log differs from the ray traced");
      switch (r.kind) {
        case rt::RayRecord::Kind::Camera: throw std::runtime_error(where + ": a second camera ray");
        case rt::RayRecord::Kind::Shadow:
          out_.shadow.push_back(call.ray);
          if (r.depth == 0)
            perLight_.at(r.light).push_back(call.ray);
          else
            out_.shadowSecondary.push_back(call.ray);
          break;
        case rt::RayRecord::Kind::Reflection: out_.reflection.push_back(call.ray); break;
        case rt::RayRecord::Kind::Refraction: out_.refraction.push_back(call.ray); break;
      }
    }
    report_.calls += log_.size();
    ++report_.pixels;
  }

  const rt::Scene& scene_;
  const RecordingIntersector& recorder_;
  RecordedRays& out_;
  RecordingReport& report_;
  rt::WhittedIntegrator integrator_;
  const rt::PinholeCamera camera_;
  std::vector<rt::RayRecord> log_;
  std::vector<std::vector<rt::Ray>> perLight_;
  rt::RayCounters counters_;
};

// What a whole rt::render on one thread asked the recorder.
struct RenderedRays {
  RenderReplay replay;
  std::vector<RayKey> all, singleShadow;
  std::vector<rt::Ray> coherentShadow;  // the rays of its transmittanceCoherent calls, in order
  std::vector<size_t> batches;          // the size of each such call
};

RenderedRays renderThrough(const rt::Scene& scene, const RecordingIntersector& recorder,
                           RecordingReport& report) {
  RenderedRays r;
  const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  recorder.clear();
  const rt::RenderResult result = rt::render(scene, recorder);
  report.renderCounts = result.rays;
  for (const auto& c : recorder.calls) {
    r.all.push_back(keyOf(c.query, c.ray));
    if (c.query == Q::Transmittance) {
      if (c.coherent)
        r.coherentShadow.push_back(c.ray);
      else
        r.singleShadow.push_back(keyOf(c.query, c.ray));
    }
  }
  r.batches = recorder.shadowBatches;
  RenderReplay& replay = r.replay;
  replay.calls = recorder.spans;
  for (uint32_t i = 0; i < replay.calls.size(); ++i)
    if (replay.calls[i].coherent && !replay.calls[i].shadow) replay.tiles.push_back(i);
  replay.tiles.push_back(uint32_t(replay.calls.size()));
  if (replay.tiles.size() < 2 || replay.tiles.front() != 0)
    throw std::runtime_error("rt::render's calls do not begin with a tile's camera batch");
  for (const auto& c : recorder.calls) {
    replay.rays.push_back(c.ray);
    replay.hits.push_back(c.hit);
    replay.transmitted.push_back(c.color);
  }
  recorder.clear();
  return r;
}

// The recorded rays against the render's, as multisets per query, and the counts per kind; sets
// the camera-hit shadow batches: the render's own when it made transmittanceCoherent calls.
void compareWithRender(RecordedRays& out, PixelRecorder& pixels, RenderedRays& rendered,
                       RecordingReport& report) {
  std::vector<RayKey> recorded;
  addKeys(recorded, Q::Closest, out.camera);
  addKeys(recorded, Q::Closest, out.reflection);
  addKeys(recorded, Q::Closest, out.refraction);
  addKeys(recorded, Q::Transmittance, out.shadow);
  const rt::RayCounters& rc = report.renderCounts;
  const bool countsMatch = rc.camera == out.camera.size() && rc.shadow == out.shadow.size() &&
                           rc.reflection == out.reflection.size() &&
                           rc.refraction == out.refraction.size();
  report.renderMismatch = countsMatch ? "" : "ray counts per kind differ; ";
  report.renderMismatch += compareMultisets(recorded, rendered.all, "all rays");
  report.batchesFromRender = !rendered.batches.empty();
  if (report.batchesFromRender) {
    // The camera-hit shadow rays exactly as the render batched them; the log's depth-0 shadow
    // rays must be the same rays, and its deeper ones the render's single transmittance calls.
    std::vector<RayKey> a, b;
    addKeys(a, Q::Transmittance, pixels.shadowFromCamera);
    addKeys(b, Q::Transmittance, rendered.coherentShadow);
    report.renderMismatch += compareMultisets(a, b, "camera-hit shadow rays");
    a.clear();
    addKeys(a, Q::Transmittance, out.shadowSecondary);
    report.renderMismatch += compareMultisets(a, rendered.singleShadow, "deeper shadow rays");
    out.shadowCamera = std::move(rendered.coherentShadow);
    size_t first = 0;
    for (size_t n : rendered.batches) {
      if (n > 0) out.shadowBatches.push_back({first, n});
      first += n;
    }
  } else {
    out.shadowCamera = std::move(pixels.shadowFromCamera);
    out.shadowBatches = std::move(pixels.tileLightBatches);
  }
  out.replay = std::move(rendered.replay);
  report.renderMatches = report.renderMismatch.empty();
}

}  // namespace

RecordedRays recordRays(const rt::Scene& scene, const rt::Intersector& intersector,
                        RecordingReport& report) {
  if (scene.image.spp != 1 || scene.image.aa != rt::Antialiasing::Stratified)
    throw std::runtime_error(
        "the scene must render one stratified sample per pixel (its pixel centre)");
  RecordedRays out;
  const RecordingIntersector recorder(intersector);
  PixelRecorder pixels(scene, recorder, out, report);
  pixels.recordImage();
  // The whole render on one thread through the recorder: the same rays, as multisets per query.
  RenderedRays rendered = renderThrough(scene, recorder, report);
  compareWithRender(out, pixels, rendered, report);
  return out;
}

}  // namespace overhead
