// Builds, warms up, times and checks rt_overhead_bench's configurations, bare Embree's and rt's.
// Every configuration traces the same recorded rays, at each thread count.
#include "overhead_runs.h"

#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <iterator>
#include <span>

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "bench_report.h"
#include "bench_stats.h"
#include "renderer.h"

namespace overhead {

namespace {

Config makeConfig(std::string kind, std::string side, std::string query, int threads, size_t rays,
                  size_t chunks) {
  Config c;
  c.kind = std::move(kind);
  c.side = std::move(side);
  c.query = std::move(query);
  c.threads = threads;
  c.rays = rays;
  c.chunks = chunks;
  return c;
}

size_t chunksOf(size_t n, size_t per) { return (n + per - 1) / per; }

// One thread count's configurations, appended to a list.
class ConfigList {
 public:
  ConfigList(std::vector<Config>& configs, const RecordedRays& rays, int threads, size_t perChunk)
      : configs_(configs), rays_(rays), threads_(threads), perChunk_(perChunk) {}

  // Chunks of 256 rays over a vector; body(rays, index of the first, count).
  void rayChunks(const std::string& kind, const std::string& side, const std::string& query,
                 const std::vector<rt::Ray>& v,
                 std::function<void(const rt::Ray*, size_t, size_t)> body) {
    Config c = makeConfig(kind, side, query, threads_, v.size(), chunksOf(v.size(), kChunkRays));
    c.chunk = [&v, body](size_t i) {
      const size_t first = i * kChunkRays, n = std::min(kChunkRays, v.size() - first);
      body(v.data() + first, first, n);
    };
    configs_.push_back(std::move(c));
  }

  // Chunks of a tile's camera-hit shadow batches (one per light).
  void batchChunks(const std::string& side, const std::string& query,
                   std::function<void(const Batch&)> body) {
    Config c = makeConfig("shadow-camera", side, query, threads_, rays_.shadowCamera.size(),
                          chunksOf(rays_.shadowBatches.size(), perChunk_));
    c.chunk = [&rays = rays_, body, perChunk = perChunk_](size_t i) {
      const size_t first = i * perChunk,
                   end = std::min(first + perChunk, rays.shadowBatches.size());
      for (size_t b = first; b < end; ++b) body(rays.shadowBatches[b]);
    };
    configs_.push_back(std::move(c));
  }

  // The ceiling: every call of the whole render replayed in order, a tile a chunk.
  void ceiling(const Ceiling& ceiling, CeilingAnswers& out) {
    const RenderReplay& replay = rays_.replay;
    Config c =
        makeConfig("all", "bare", kCeilingQuery, threads_, replay.rays.size(), replay.tileCount());
    c.chunk = [&ceiling, &replay, &out](size_t i) { ceiling.replayTile(replay, i, out); };
    configs_.push_back(std::move(c));
  }

  // A whole rt::render per pass.
  void render(const rt::Scene& scene, const rt::EmbreeIntersector& is, const std::string& query) {
    Config c = makeConfig("all", "rt", query, threads_, 0, 0);
    c.whole = [&scene, &is] { return size_t(rt::render(scene, is).rays.traced()); };
    configs_.push_back(std::move(c));
  }

 private:
  std::vector<Config>& configs_;
  const RecordedRays& rays_;
  int threads_;
  size_t perChunk_;
};

std::unique_ptr<Answers> makeAnswers(const RecordedRays& rays) {
  const size_t nc = rays.camera.size(), ns = rays.shadow.size(), nsc = rays.shadowCamera.size(),
               nss = rays.shadowSecondary.size(), nrl = rays.reflection.size(),
               nrr = rays.refraction.size();
  auto o = std::make_unique<Answers>();
  Answers& r = *o;
  r.bareCam1.resize(nc), r.bareCam16.resize(nc), r.bareCamCopy.resize(nc), r.bareRefl.resize(nrl),
      r.bareRefr.resize(nrr);
  r.bareSh1.resize(ns), r.bareShCam1.resize(nsc), r.bareShCam16.resize(nsc),
      r.bareShDense.resize(nsc), r.bareShSec.resize(nss);
  r.bareShOpaque.resize(ns), r.bareShCamOpaque.resize(nsc);
  r.rtCam.resize(nc), r.rtCamOff.resize(nc), r.rtCamOn.resize(nc), r.rtRefl.resize(nrl),
      r.rtRefr.resize(nrr);
  r.rtSh.resize(ns), r.rtShCamOn.resize(nsc), r.rtShCamOff.resize(nsc);
  r.ceiling = CeilingAnswers(rays.replay.rays.size());
  return o;
}

// Bare Embree: closest hit on rt's own RTCScene, occlusion on the copies.
void addBareConfigs(ConfigList& list, Answers& r, const Subjects& s, const RecordedRays& rays) {
  const RTCScene native = s.native;
  const BareScene& bare = s.bare;
  const BareScene& bareOpaque = s.bareOpaque;
  list.rayChunks("camera", "bare", "rtcIntersect1 coherent", rays.camera,
                 [&r, native](const rt::Ray* p, size_t f, size_t n) {
                   bareIntersect1(native, p, n, RTC_INTERSECT_CONTEXT_FLAG_COHERENT,
                                  r.bareCam1.data() + f);
                 });
  list.rayChunks("camera", "bare", "rtcIntersect16", rays.camera,
                 [&r, native](const rt::Ray* p, size_t f, size_t n) {
                   bareIntersect16(native, p, n, r.bareCam16.data() + f);
                 });
  list.rayChunks("camera", "bare", "rtcIntersect1 coherent (copy)", rays.camera,
                 [&r, &bare](const rt::Ray* p, size_t f, size_t n) {
                   bareIntersect1(bare.scene(), p, n, RTC_INTERSECT_CONTEXT_FLAG_COHERENT,
                                  r.bareCamCopy.data() + f);
                 });
  list.rayChunks("shadow", "bare", "rtcOccluded1", rays.shadow,
                 [&r, &bare](const rt::Ray* p, size_t f, size_t n) {
                   bareOccluded1(bare.scene(), p, n, r.bareSh1.data() + f);
                 });
  list.batchChunks("bare", "rtcOccluded1", [&r, &rays, &bare](const Batch& b) {
    bareOccluded1(bare.scene(), rays.shadowCamera.data() + b.first, b.count,
                  r.bareShCam1.data() + b.first);
  });
  list.batchChunks("bare", "rtcOccluded16", [&r, &rays, &bare](const Batch& b) {
    bareOccluded16(bare.scene(), rays.shadowCamera.data() + b.first, b.count,
                   r.bareShCam16.data() + b.first);
  });
  list.rayChunks("shadow-camera", "bare", "rtcOccluded16 dense", rays.shadowCamera,
                 [&r, &bare](const rt::Ray* p, size_t f, size_t n) {
                   bareOccluded16(bare.scene(), p, n, r.bareShDense.data() + f);
                 });
  list.rayChunks("shadow", "bare", "rtcOccluded1 (glass blocks)", rays.shadow,
                 [&r, &bareOpaque](const rt::Ray* p, size_t f, size_t n) {
                   bareOccluded1(bareOpaque.scene(), p, n, r.bareShOpaque.data() + f);
                 });
  list.batchChunks("bare", "rtcOccluded16 (glass blocks)",
                   [&r, &rays, &bareOpaque](const Batch& b) {
                     bareOccluded16(bareOpaque.scene(), rays.shadowCamera.data() + b.first, b.count,
                                    r.bareShCamOpaque.data() + b.first);
                   });
  list.rayChunks("shadow-secondary", "bare", "rtcOccluded1", rays.shadowSecondary,
                 [&r, &bare](const rt::Ray* p, size_t f, size_t n) {
                   bareOccluded1(bare.scene(), p, n, r.bareShSec.data() + f);
                 });
  list.rayChunks("reflection", "bare", "rtcIntersect1", rays.reflection,
                 [&r, native](const rt::Ray* p, size_t f, size_t n) {
                   bareIntersect1(native, p, n, RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT,
                                  r.bareRefl.data() + f);
                 });
  list.rayChunks("refraction", "bare", "rtcIntersect1", rays.refraction,
                 [&r, native](const rt::Ray* p, size_t f, size_t n) {
                   bareIntersect1(native, p, n, RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT,
                                  r.bareRefr.data() + f);
                 });
  list.ceiling(s.ceiling, r.ceiling);
}

// rt through its Intersector, and whole renders.
void addRtConfigs(ConfigList& list, Answers& r, const Subjects& s, const RecordedRays& rays) {
  const rt::EmbreeIntersector& rtOn = s.rtOn;
  const rt::EmbreeIntersector& rtOff = s.rtOff;
  const auto single = [](const rt::Intersector& is, std::vector<rt::Hit>& out) {
    return [&is, &out](const rt::Ray* p, size_t f, size_t n) {
      for (size_t i = 0; i < n; ++i) {
        out[f + i] = rt::Hit{};
        is.intersect(p[i], out[f + i]);
      }
    };
  };
  list.rayChunks("camera", "rt", "intersect", rays.camera, single(rtOn, r.rtCam));
  list.rayChunks("camera", "rt", "intersectCoherent packets off", rays.camera,
                 [&r, &rtOff](const rt::Ray* p, size_t f, size_t n) {
                   rtOff.intersectCoherent(std::span(p, n), std::span(r.rtCamOff.data() + f, n));
                 });
  list.rayChunks("camera", "rt", "intersectCoherent packets on", rays.camera,
                 [&r, &rtOn](const rt::Ray* p, size_t f, size_t n) {
                   rtOn.intersectCoherent(std::span(p, n), std::span(r.rtCamOn.data() + f, n));
                 });
  list.rayChunks("shadow", "rt", "transmittance", rays.shadow,
                 [&r, &rtOn](const rt::Ray* p, size_t f, size_t n) {
                   for (size_t i = 0; i < n; ++i) r.rtSh[f + i] = rtOn.transmittance(p[i]);
                 });
  list.batchChunks("rt", "transmittanceCoherent packets off", [&r, &rays, &rtOff](const Batch& b) {
    rtOff.transmittanceCoherent(std::span(rays.shadowCamera.data() + b.first, b.count),
                                std::span(r.rtShCamOff.data() + b.first, b.count));
  });
  list.batchChunks("rt", "transmittanceCoherent packets on", [&r, &rays, &rtOn](const Batch& b) {
    rtOn.transmittanceCoherent(std::span(rays.shadowCamera.data() + b.first, b.count),
                               std::span(r.rtShCamOn.data() + b.first, b.count));
  });
  list.rayChunks("reflection", "rt", "intersect", rays.reflection, single(rtOn, r.rtRefl));
  list.rayChunks("refraction", "rt", "intersect", rays.refraction, single(rtOn, r.rtRefr));
  list.render(s.scene, rtOff, "render packets off");
  list.render(s.scene, rtOn, "render packets on");
}

double processCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

struct Timing {
  double wall = 0.0, cpu = 0.0;
};

Timing runOnce(Config& c) {
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(c.threads));
  const double cpuStart = processCpuSeconds();
  const auto start = bench::Clock::now();
  for (int p = 0; p < c.passes; ++p) {
    if (c.whole) {
      c.rays = c.whole();
      continue;
    }
    tbb::parallel_for(tbb::blocked_range<size_t>(0, c.chunks),
                      [&](const tbb::blocked_range<size_t>& r) {
                        _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
                        _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
                        for (size_t i = r.begin(); i != r.end(); ++i) c.chunk(i);
                      });
  }
  return {bench::secondsSince(start), processCpuSeconds() - cpuStart};
}

}  // namespace

std::vector<Config> makeConfigs(const Options& opt, const Subjects& subjects,
                                const RecordedRays& rays,
                                std::vector<std::unique_ptr<Answers>>& answers) {
  const size_t perChunk = std::max<size_t>(1, subjects.scene.lights.size());
  std::vector<Config> configs;
  for (const int threads : opt.threads) {
    answers.push_back(makeAnswers(rays));
    ConfigList list(configs, rays, threads, perChunk);
    addBareConfigs(list, *answers.back(), subjects, rays);
    addRtConfigs(list, *answers.back(), subjects, rays);
  }
  // Each kind's bare and rt runs next to each other, so that a repetition's pair meets the same
  // load.
  const auto kindOrder = [](const std::string& k) {
    const char* order[] = {
        "camera", "shadow", "shadow-camera", "shadow-secondary", "reflection", "refraction", "all"};
    return size_t(std::find(std::begin(order), std::end(order), k) - std::begin(order));
  };
  std::stable_sort(configs.begin(), configs.end(), [&](const Config& a, const Config& b) {
    return a.threads != b.threads ? a.threads < b.threads : kindOrder(a.kind) < kindOrder(b.kind);
  });
  if (!opt.only.empty())
    configs.erase(std::remove_if(configs.begin(), configs.end(),
                                 [&](const Config& c) {
                                   return c.label().find(opt.only) == std::string::npos;
                                 }),
                  configs.end());
  return configs;
}

void warmUp(std::vector<Config>& configs, double minSeconds) {
  for (Config& c : configs) {
    const double s = runOnce(c).wall;
    c.passes = int(std::clamp(std::ceil(minSeconds / std::max(s, 1e-9)), 1.0, 100000.0));
  }
}

void timeRepetitions(std::vector<Config>& configs, int reps) {
  bench::interleave(
      configs, reps,
      [](Config& c) {
        const Timing s = runOnce(c);
        c.mrays.push_back(double(c.rays) * double(c.passes) / s.wall * 1e-6);
        c.cpuMrays.push_back(double(c.rays) * double(c.passes) / s.cpu * 1e-6);
      },
      [reps](int rep) {
        std::printf("  repetition %d of %d done\n", rep + 1, reps);
        std::fflush(stdout);
      });
}

namespace {

size_t countIf(size_t n, const std::function<bool(size_t)>& pred) {
  size_t k = 0;
  for (size_t i = 0; i < n; ++i) k += size_t(pred(i));
  return k;
}

bool sameHit(const BareHit& a, const BareHit& b) {
  return std::memcmp(&a.t, &b.t, 4) == 0 && a.geomID == b.geomID && a.primID == b.primID;
}

// rt's hit against bare: a BVH hit must be bare's (same t); a plane hit must lie before bare's.
size_t disagree(const std::vector<BareHit>& b, const std::vector<rt::Hit>& h, size_t& planes) {
  size_t bad = 0;
  planes = 0;
  for (size_t i = 0; i < b.size(); ++i) {
    if (h[i].kind == rt::ShapeKind::Plane) {
      ++planes;
      bad += size_t(!(h[i].t <= b[i].t));
    } else {
      bad += size_t(h[i].found() != (b[i].geomID != RTC_INVALID_GEOMETRY_ID) ||
                    (h[i].found() && h[i].t != b[i].t));
    }
  }
  return bad;
}

std::string shadowCheck(const char* what, const std::vector<uint8_t>& b,
                        const std::vector<rt::Color>& t) {
  size_t bareOnly = 0, rtOnly = 0, blocked = 0;
  for (size_t i = 0; i < b.size(); ++i) {
    const bool rtBlocked = t[i].x == 0.0f && t[i].y == 0.0f && t[i].z == 0.0f;
    blocked += size_t(rtBlocked);
    bareOnly += size_t(b[i] && !rtBlocked);
    rtOnly += size_t(rtBlocked && !b[i]);
  }
  return std::string(what) + ": rt blocks " + std::to_string(blocked) + " of " +
         std::to_string(b.size()) + "; blocked by bare only: " + std::to_string(bareOnly) +
         ", by rt only: " + std::to_string(rtOnly) + " (the plane, outside bare Embree)";
}

}  // namespace

std::vector<std::string> checkAnswers(const Answers& r, const RecordedRays& rays) {
  const size_t nc = rays.camera.size(), ns = rays.shadow.size(), nsc = rays.shadowCamera.size();
  std::vector<std::string> checks;
  checks.push_back("bare rtcIntersect16 and rtcIntersect1 differ on " +
                   std::to_string(countIf(
                       nc, [&](size_t i) { return !sameHit(r.bareCam1[i], r.bareCam16[i]); })) +
                   " of " + std::to_string(nc) + " camera rays (t, geomID, primID)");
  checks.push_back("the bare copy and rt's RTCScene differ on " +
                   std::to_string(countIf(
                       nc, [&](size_t i) { return !sameHit(r.bareCam1[i], r.bareCamCopy[i]); })) +
                   " of " + std::to_string(nc) + " camera rays");
  size_t planes = 0;
  const struct {
    const char* what;
    const std::vector<BareHit>& b;
    const std::vector<rt::Hit>& h;
  } pairs[] = {{"camera intersect()", r.bareCam1, r.rtCam},
               {"camera intersectCoherent packets off", r.bareCam1, r.rtCamOff},
               {"camera intersectCoherent packets on", r.bareCam16, r.rtCamOn},
               {"reflection", r.bareRefl, r.rtRefl},
               {"refraction", r.bareRefr, r.rtRefr}};
  for (const auto& p : pairs) {
    const size_t bad = disagree(p.b, p.h, planes);
    checks.push_back(std::string(p.what) + ": rt and bare disagree on " + std::to_string(bad) +
                     " of " + std::to_string(p.b.size()) + " rays (" + std::to_string(planes) +
                     " rt hits on the plane, which bare Embree lacks)");
  }
  checks.push_back(shadowCheck("shadow transmittance()", r.bareSh1, r.rtSh));
  checks.push_back(shadowCheck("camera-hit shadow, packets on", r.bareShCam16, r.rtShCamOn));
  checks.push_back(shadowCheck("camera-hit shadow, packets off", r.bareShCam1, r.rtShCamOff));
  checks.push_back("bare rtcOccluded16 per batch, dense and rtcOccluded1 differ on " +
                   std::to_string(countIf(nsc,
                                          [&](size_t i) {
                                            return r.bareShCam16[i] != r.bareShCam1[i] ||
                                                   r.bareShDense[i] != r.bareShCam1[i];
                                          })) +
                   " camera-hit shadow rays");
  checks.push_back(
      "plain any-hit (glass blocks) blocks " +
      std::to_string(countIf(ns, [&](size_t i) { return r.bareShOpaque[i] != 0; })) + " of " +
      std::to_string(ns) + " shadow rays, " +
      std::to_string(countIf(nsc, [&](size_t i) { return r.bareShCamOpaque[i] != 0; })) + " of " +
      std::to_string(nsc) + " camera-hit ones");
  const std::string ceiling = compareCeiling(rays.replay, r.ceiling);
  checks.push_back("the ceiling's replay of " + std::to_string(rays.replay.calls.size()) +
                   " calls in " + std::to_string(rays.replay.tileCount()) + " tiles (" +
                   std::to_string(rays.replay.rays.size()) + " rays) and rt::render's answers: " +
                   (ceiling.empty() ? std::string("the same on every ray") : ceiling));
  const size_t transDiff =
      countIf(nsc, [&](size_t i) { return r.rtShCamOn[i] != r.rtShCamOff[i]; });
  checks.push_back("rt transmittanceCoherent packets on and off differ on " +
                   std::to_string(transDiff) + " rays");
  return checks;
}

}  // namespace overhead
