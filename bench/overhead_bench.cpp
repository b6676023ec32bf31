// rt's overhead over bare Embree, on exactly the rays one render of a scene traces (default
// scenes/whitted.json at its own size, 640×480).
//
//   rt_overhead_bench [--scene FILE.json] [--out FILE.csv] [--md FILE.md] [--reps N]
//                     [--min-seconds S] [--threads N,N] [--only TEXT]
//
// 1. Recording. Every pixel centre is traced on one thread, the pixels in the order of the
//    renderer's packets: 16×16 tiles in rows, 4×4 blocks in rows within a tile, pixels in rows
//    within a block, so each 16 consecutive camera rays are one block. Each block's camera rays go
//    through intersectCoherent as one batch, then each pixel through
//    WhittedIntegrator::shadeCameraRay with the ray log set; the log gives each ray's kind and
//    depth, the shadow ray's entry holds its tMax (t), and camera, reflection and refraction rays
//    are unbounded (tMax = ∞). The integrator traces through a recording intersector, and the
//    logged rays must equal the calls it saw, bit for bit and in order; then a whole rt::render on
//    one thread through the same recorder must trace the same multiset of rays (per query: closest
//    hit or transmittance) and the same counts per kind.
//    The shadow rays from camera hits are kept as rt::render batched them: the rays of each of its
//    transmittanceCoherent calls (one per tile and light; rt cuts each into packets of 16 in order),
//    checked to be the log's depth-0 shadow rays. A renderer that makes no such call (before the
//    packet code) gets the same batches built from the log: per tile and light, in pixel order.
//
// 2. Bare Embree, no shading, the rays converted from rt's Ray in the timed loop (tnear 0, mask
//    −1, a fresh context per query):
//    - closest hit on rt's own committed RTCScene (EmbreeIntersector::nativeScene()): rtcIntersect1
//      (context COHERENT for camera rays, INCOHERENT for reflection and refraction) and rtcIntersect16
//      on each 4×4 block (COHERENT). Safe: the closest-hit callbacks of rt's scene (analytic shapes;
//      cut-out filters on meshes) read only their geometry's user data and the context's instID.
//    - occlusion on a bare copy of the same geometry: rt's scene sets an occlusion filter on its
//      translucent geometry (here the sphere user geometry, for the glass sphere) which reads rt's
//      private shadow context; a plain RTCIntersectContext there is undefined behaviour. The copy,
//      on a device of its own and with the same build quality, shares the meshes' vertex and index
//      arrays, and puts the analytic shapes in user geometry whose callbacks call rt's own routine
//      (rt::intersectAnalytic, rt::analyticBounds); there is no filter on them: the occluded
//      callback computes a shape's roots and counts a root of an opaque shape as occlusion, a
//      translucent one's as nothing (rt's filter records it as a crossing and rejects it); a
//      translucent mesh rejects every hit in a context-free filter. So bare answers blocked/not as
//      rt does, with the same primitive tests, without rt's filter calls and transmittance product.
//      A second copy makes every surface opaque (a plain any-hit query; the glass then blocks): the
//      price of translucent shadows in bare Embree. rtcOccluded1 (INCOHERENT, as rt's
//      transmittance) on every shadow ray, and rtcOccluded16 (INCOHERENT, as rt's shadow packets)
//      on the renderer's batches of camera-hit shadow rays, 16 consecutive rays a packet (and, for
//      comparison, on the same rays in dense groups of 16 across batch boundaries). The copy's
//      rtcIntersect1 camera rate is timed next to nativeScene's, as a check that the copy is no
//      cheaper to traverse.
//    Planes are not in Embree's BVH in rt (it tests them beside it, in double): bare Embree does not
//    see the floor, and that test is part of the overhead measured.
//
// 3. rt through its Intersector on the same rays: intersect() per ray, intersectCoherent() per
//    tile (256 rays) with EmbreeOptions::packets on and off, transmittance() per ray,
//    transmittanceCoherent() per batch with packets on and off; and rt::render over the whole image
//    with packets on and off (Mrays/s over RayCounters::traced(), wall time of the call).
//
// Every configuration at each thread count (tbb::global_control; rays in chunks of 256 rays, or of
// one tile's shadow batches, by tbb::parallel_for; FTZ/DAZ set at the start of each task). Each run
// repeats its pass until it lasts --min-seconds; repetitions are interleaved (every repetition runs
// every configuration, a kind's bare and rt runs next to each other, the starting one rotating).
// Rates are medians over the repetitions, per wall second and per second of the process's CPU time;
// rt/bare is the median over repetitions of the ratio within one repetition.
//
// Bare throughput on the render's mix: total rays / Σ_kind (rays of the kind / bare rate). The single
// mix takes rtcIntersect1 and rtcOccluded1 for every ray; the packet mix takes rtcIntersect16 for
// camera rays, rtcOccluded16 for the camera-hit shadow batches and single rays for the rest, as rt
// does. Writes FILE.csv (one row per configuration and thread count) and FILE.md; a section of an
// existing FILE.md headed "## Profile" is kept (written by hand from perf).
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "analytic_shapes.h"
#include "camera.h"
#include "embree_intersector.h"
#include "integrator.h"
#include "renderer.h"
#include "scene_loader.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr int kTileSide = 16, kBlockSide = 4;
constexpr size_t kLanes = 16;
constexpr size_t kChunkRays = 256;    // a tile's camera rays

struct Options {
  std::string scene = RT_SOURCE_DIR "/scenes/whitted.json";
  std::string out = RT_SOURCE_DIR "/bench/results/overhead.csv";
  std::string md;  // default: beside out, .md
  int reps = 7;
  double minSeconds = 0.3;
  std::vector<int> threads = {1, 2};
  std::string only;  // run only configurations whose label contains this (for profiling)
};

[[noreturn]] void usage(const std::string& message) {
  std::fprintf(stderr,
               "rt_overhead_bench: %s\nusage: rt_overhead_bench [--scene FILE.json] [--out FILE.csv] [--md FILE.md] "
               "[--reps N] [--min-seconds S] [--threads N,N] [--only TEXT]\n",
               message.c_str());
  std::exit(2);
}

double number(const char* s, const std::string& what, double lo, double hi) {
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (end == s || *end != '\0' || !(v >= lo && v <= hi)) usage(what);
  return v;
}

Options parseOptions(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (i + 1 >= argc) usage("missing value after " + arg);
    const char* value = argv[++i];
    if (arg == "--scene") o.scene = value;
    else if (arg == "--out") o.out = value;
    else if (arg == "--md") o.md = value;
    else if (arg == "--only") o.only = value;
    else if (arg == "--reps") o.reps = int(number(value, "--reps wants an integer from 1 to 100", 1, 100));
    else if (arg == "--min-seconds") o.minSeconds = number(value, "--min-seconds wants seconds from 0 to 60", 0, 60);
    else if (arg == "--threads") {
      o.threads.clear();
      std::stringstream ss(value);
      std::string item;
      while (std::getline(ss, item, ','))
        o.threads.push_back(int(number(item.c_str(), "--threads wants counts from 1 to 256", 1, 256)));
    } else {
      usage("unknown option " + arg);
    }
  }
  if (o.md.empty()) o.md = (fs::path(o.out).parent_path() / fs::path(o.out).stem()).string() + ".md";
  return o;
}

// ---------------------------------------------------------------------------------------------
// Recording

// Sees every query the integrator or the renderer makes and keeps the ray as passed, and for the
// coherent queries each call's batch. One thread only.
class RecordingIntersector final : public rt::Intersector {
 public:
  enum class Query : uint8_t { Closest, Transmittance };
  struct Call {
    Query query;
    bool coherent;
    rt::Ray ray;
  };

  explicit RecordingIntersector(const rt::Intersector& inner) : inner_(inner) {}

  rt::IntersectorStats stats() const override { return inner_.stats(); }
  bool intersect(const rt::Ray& ray, rt::Hit& hit) const override {
    calls.push_back({Query::Closest, false, ray});
    return inner_.intersect(ray, hit);
  }
  void intersectCoherent(std::span<const rt::Ray> rays, std::span<rt::Hit> hits) const override {
    for (const rt::Ray& r : rays) calls.push_back({Query::Closest, true, r});
    inner_.intersectCoherent(rays, hits);
  }
  rt::Color transmittance(const rt::Ray& ray) const override {
    calls.push_back({Query::Transmittance, false, ray});
    return inner_.transmittance(ray);
  }
  void transmittanceCoherent(std::span<const rt::Ray> rays, std::span<rt::Color> out) const override {
    shadowBatches.push_back(rays.size());
    for (const rt::Ray& r : rays) calls.push_back({Query::Transmittance, true, r});
    inner_.transmittanceCoherent(rays, out);
  }

  void clear() const {
    calls.clear();
    shadowBatches.clear();
  }

  mutable std::vector<Call> calls;
  mutable std::vector<size_t> shadowBatches;  // the size of each transmittanceCoherent call

 private:
  const rt::Intersector& inner_;
};

bool sameBits(const rt::Ray& a, const rt::Ray& b) {
  return std::memcmp(&a.origin, &b.origin, sizeof a.origin) == 0 &&
         std::memcmp(&a.direction, &b.direction, sizeof a.direction) == 0 &&
         std::memcmp(&a.tMax, &b.tMax, sizeof a.tMax) == 0;
}

struct Batch {
  size_t first = 0, count = 0;
};

struct RecordedRays {
  std::vector<rt::Ray> camera;           // tiles, 4×4 blocks, rows
  std::vector<rt::Ray> shadow;           // every shadow ray, in trace order
  std::vector<rt::Ray> shadowCamera;     // those from camera hits, in the render's batches
  std::vector<Batch> shadowBatches;      // into shadowCamera: one per transmittanceCoherent call
  std::vector<rt::Ray> shadowSecondary;  // those from deeper hits (traced one by one in rt)
  std::vector<rt::Ray> reflection, refraction;
  size_t total() const { return camera.size() + shadow.size() + reflection.size() + refraction.size(); }
};

struct RecordingReport {
  size_t pixels = 0, calls = 0;
  bool renderMatches = false;
  std::string renderMismatch;
  rt::RayCounters renderCounts;
  // Where the camera-hit shadow batches come from: rt::render's own transmittanceCoherent calls,
  // or (a renderer that makes none) per tile and light from the log.
  bool batchesFromRender = false;
};

// Rays as sortable keys: query, then the ray's bits.
using RayKey = std::array<uint32_t, 8>;
RayKey keyOf(RecordingIntersector::Query q, const rt::Ray& r) {
  RayKey k{};
  k[0] = uint32_t(q);
  std::memcpy(&k[1], &r.origin, 12);
  std::memcpy(&k[4], &r.direction, 12);
  std::memcpy(&k[7], &r.tMax, 4);
  return k;
}

void addKeys(std::vector<RayKey>& keys, RecordingIntersector::Query q, const std::vector<rt::Ray>& rays) {
  for (const rt::Ray& r : rays) keys.push_back(keyOf(q, r));
}

// "" when a and b hold the same rays (as multisets), else what differs.
std::string compareMultisets(std::vector<RayKey> a, std::vector<RayKey> b, const std::string& what) {
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  if (a == b) return "";
  size_t common = 0;
  for (size_t i = 0, j = 0; i < a.size() && j < b.size();) {
    if (a[i] == b[j]) ++common, ++i, ++j;
    else if (a[i] < b[j]) ++i;
    else ++j;
  }
  return what + ": " + std::to_string(a.size() - common) + " of " + std::to_string(a.size()) +
         " recorded rays are not among the " + std::to_string(b.size()) + " rendered; ";
}

RecordedRays recordRays(const rt::Scene& scene, const rt::Intersector& intersector, RecordingReport& report) {
  using Q = RecordingIntersector::Query;
  const int width = scene.image.width, height = scene.image.height;
  if (scene.image.spp != 1 || scene.image.aa != rt::Antialiasing::Stratified)
    throw std::runtime_error("the scene must render one stratified sample per pixel (its pixel centre)");
  RecordedRays out;
  RecordingIntersector recorder(intersector);
  rt::WhittedIntegrator integrator(scene, recorder);
  const rt::PinholeCamera camera(scene.camera, width, height);
  std::vector<rt::RayRecord> log;
  integrator.setRayLog(&log);
  std::vector<rt::Ray> shadowFromCamera;  // in the log's order
  std::vector<Batch> tileLightBatches;    // into it, per tile and light (used if the render makes none)
  std::vector<std::vector<rt::Ray>> perLight(scene.lights.size());
  rt::RayCounters counters;
  for (int ty = 0; ty < height; ty += kTileSide)
    for (int tx = 0; tx < width; tx += kTileSide) {
      for (auto& l : perLight) l.clear();
      for (int by = ty; by < std::min(ty + kTileSide, height); by += kBlockSide)
        for (int bx = tx; bx < std::min(tx + kTileSide, width); bx += kBlockSide) {
          // The block's camera rays as one coherent batch, as the renderer traces them.
          std::vector<rt::Ray> block;
          std::vector<std::pair<int, int>> pixels;
          for (int y = by; y < std::min(by + kBlockSide, height); ++y)
            for (int x = bx; x < std::min(bx + kBlockSide, width); ++x) {
              block.push_back(camera.ray(x + 0.5, y + 0.5));
              pixels.emplace_back(x, y);
            }
          std::vector<rt::Hit> hits(block.size());
          recorder.intersectCoherent(block, hits);
          for (size_t p = 0; p < block.size(); ++p) {
            const auto [x, y] = pixels[p];
            const std::string where = "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ")";
            log.clear();
            recorder.clear();
            integrator.shadeCameraRay(block[p], hits[p], counters);
            // The log's first ray is the camera ray; the others were traced while shading, in order.
            if (log.empty() || log[0].kind != rt::RayRecord::Kind::Camera ||
                !sameBits(rt::Ray{log[0].origin, log[0].direction, kInf}, block[p]))
              throw std::runtime_error(where + ": the log does not start with the camera ray");
            out.camera.push_back(block[p]);
            if (log.size() != recorder.calls.size() + 1)
              throw std::runtime_error(where + ": the log holds " + std::to_string(log.size() - 1) +
                                       " secondary rays, the intersector saw " + std::to_string(recorder.calls.size()));
            for (size_t i = 1; i < log.size(); ++i) {
              const rt::RayRecord& r = log[i];
              const bool shadow = r.kind == rt::RayRecord::Kind::Shadow;
              // The log's t is the shadow ray's tMax; the other kinds are traced unbounded.
              const rt::Ray logged{r.origin, r.direction, shadow ? r.t : kInf};
              const auto& call = recorder.calls[i - 1];
              if ((call.query == Q::Transmittance) != shadow || !sameBits(logged, call.ray))
                throw std::runtime_error(where + ", ray " + std::to_string(i) + ": the log differs from the ray traced");
              switch (r.kind) {
                case rt::RayRecord::Kind::Camera: throw std::runtime_error(where + ": a second camera ray");
                case rt::RayRecord::Kind::Shadow:
                  out.shadow.push_back(call.ray);
                  if (r.depth == 0) perLight.at(r.light).push_back(call.ray);
                  else out.shadowSecondary.push_back(call.ray);
                  break;
                case rt::RayRecord::Kind::Reflection: out.reflection.push_back(call.ray); break;
                case rt::RayRecord::Kind::Refraction: out.refraction.push_back(call.ray); break;
              }
            }
            report.calls += log.size();
            ++report.pixels;
          }
        }
      for (const auto& l : perLight) {
        if (l.empty()) continue;
        tileLightBatches.push_back({shadowFromCamera.size(), l.size()});
        shadowFromCamera.insert(shadowFromCamera.end(), l.begin(), l.end());
      }
    }
  integrator.setRayLog(nullptr);

  // The whole render on one thread through the recorder: the same rays, as multisets per query.
  std::vector<rt::Ray> renderedCoherentShadow;
  std::vector<RayKey> rendered, renderedSingleShadow;
  std::vector<size_t> renderBatches;
  {
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    recorder.clear();
    const rt::RenderResult result = rt::render(scene, recorder);
    report.renderCounts = result.rays;
    for (const auto& c : recorder.calls) {
      rendered.push_back(keyOf(c.query, c.ray));
      if (c.query == Q::Transmittance) {
        if (c.coherent) renderedCoherentShadow.push_back(c.ray);
        else renderedSingleShadow.push_back(keyOf(c.query, c.ray));
      }
    }
    renderBatches = recorder.shadowBatches;
    recorder.clear();
  }
  std::vector<RayKey> recorded;
  addKeys(recorded, Q::Closest, out.camera);
  addKeys(recorded, Q::Closest, out.reflection);
  addKeys(recorded, Q::Closest, out.refraction);
  addKeys(recorded, Q::Transmittance, out.shadow);
  const rt::RayCounters& rc = report.renderCounts;
  const bool countsMatch = rc.camera == out.camera.size() && rc.shadow == out.shadow.size() &&
                           rc.reflection == out.reflection.size() && rc.refraction == out.refraction.size();
  report.renderMismatch = countsMatch ? "" : "ray counts per kind differ; ";
  report.renderMismatch += compareMultisets(recorded, rendered, "all rays");
  report.batchesFromRender = !renderBatches.empty();
  if (report.batchesFromRender) {
    // The camera-hit shadow rays exactly as the render batched them; the log's depth-0 shadow
    // rays must be the same rays, and its deeper ones the render's single transmittance calls.
    std::vector<RayKey> a, b;
    addKeys(a, Q::Transmittance, shadowFromCamera);
    addKeys(b, Q::Transmittance, renderedCoherentShadow);
    report.renderMismatch += compareMultisets(a, b, "camera-hit shadow rays");
    a.clear();
    addKeys(a, Q::Transmittance, out.shadowSecondary);
    report.renderMismatch += compareMultisets(a, renderedSingleShadow, "deeper shadow rays");
    out.shadowCamera = std::move(renderedCoherentShadow);
    size_t first = 0;
    for (size_t n : renderBatches) {
      if (n > 0) out.shadowBatches.push_back({first, n});
      first += n;
    }
  } else {
    out.shadowCamera = std::move(shadowFromCamera);
    out.shadowBatches = std::move(tileLightBatches);
  }
  report.renderMatches = report.renderMismatch.empty();
  return out;
}

// ---------------------------------------------------------------------------------------------
// Bare Embree

void setRay(RTCRay& r, const rt::Ray& ray) {
  r.org_x = ray.origin.x, r.org_y = ray.origin.y, r.org_z = ray.origin.z;
  r.dir_x = ray.direction.x, r.dir_y = ray.direction.y, r.dir_z = ray.direction.z;
  r.tnear = 0.0f;
  r.tfar = ray.tMax;
  r.time = 0.0f;
  r.mask = ~0u;
  r.id = 0;
  r.flags = 0;
}

template <class Packet>
void setLane(Packet& r, size_t i, const rt::Ray& ray) {
  r.org_x[i] = ray.origin.x, r.org_y[i] = ray.origin.y, r.org_z[i] = ray.origin.z;
  r.dir_x[i] = ray.direction.x, r.dir_y[i] = ray.direction.y, r.dir_z[i] = ray.direction.z;
  r.tnear[i] = 0.0f;
  r.tfar[i] = ray.tMax;
  r.time[i] = 0.0f;
  r.mask[i] = ~0u;
  r.id[i] = unsigned(i);
  r.flags[i] = 0;
}

// What a bare closest-hit query returns; enough to compare with rt's answer.
struct BareHit {
  float t = kInf;
  unsigned geomID = RTC_INVALID_GEOMETRY_ID, primID = 0;
};

void bareIntersect1(RTCScene scene, const rt::Ray* rays, size_t n, RTCIntersectContextFlags flags, BareHit* out) {
  for (size_t i = 0; i < n; ++i) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = flags;
    RTCRayHit rh;
    setRay(rh.ray, rays[i]);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &context, &rh);
    const bool found = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;  // a miss leaves the hit untouched
    out[i] = {found ? rh.ray.tfar : kInf, rh.hit.geomID, found ? rh.hit.primID : 0u};
  }
}

// Consecutive groups of 16; the last may be partial (valid mask).
void bareIntersect16(RTCScene scene, const rt::Ray* rays, size_t n, BareHit* out) {
  for (size_t first = 0; first < n; first += kLanes) {
    const size_t m = std::min(kLanes, n - first);
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[kLanes];
    for (size_t i = 0; i < kLanes; ++i) {
      valid[i] = i < m ? -1 : 0;
      setLane(rh.ray, i, i < m ? rays[first + i] : rt::Ray{glm::vec3(0.0f), glm::vec3(0, 0, 1), 0.0f});
      rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcIntersect16(valid, scene, &context, &rh);
    for (size_t i = 0; i < m; ++i) {
      const bool found = rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
      out[first + i] = {found ? rh.ray.tfar[i] : kInf, rh.hit.geomID[i], found ? rh.hit.primID[i] : 0u};
    }
  }
}

void bareOccluded1(RTCScene scene, const rt::Ray* rays, size_t n, uint8_t* blocked) {
  for (size_t i = 0; i < n; ++i) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);  // INCOHERENT, as rt's transmittance()
    RTCRay r;
    setRay(r, rays[i]);
    rtcOccluded1(scene, &context, &r);
    blocked[i] = r.tfar == -kInf;
  }
}

void bareOccluded16(RTCScene scene, const rt::Ray* rays, size_t n, uint8_t* blocked) {
  for (size_t first = 0; first < n; first += kLanes) {
    const size_t m = std::min(kLanes, n - first);
    alignas(64) RTCRay16 r;
    alignas(64) int valid[kLanes];
    for (size_t i = 0; i < kLanes; ++i) {
      valid[i] = i < m ? -1 : 0;
      setLane(r, i, i < m ? rays[first + i] : rt::Ray{glm::vec3(0.0f), glm::vec3(0, 0, 1), 0.0f});
    }
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);  // INCOHERENT, as rt's shadow packets
    rtcOccluded16(valid, scene, &context, &r);
    for (size_t i = 0; i < m; ++i) blocked[first + i] = r.tfar[i] == -kInf;
  }
}

// The bare copy of the geometry rt puts in Embree (meshes baked into world space and analytic
// shapes; planes stay outside, as in rt), with no occlusion filter on analytic shapes.
class BareScene {
 public:
  // Translucency::PassThrough: a translucent surface's hits are found and passed over, so answers
  // match rt's; Translucency::Blocks: every surface occludes (a plain any-hit query).
  enum class Translucency { PassThrough, Blocks };

  BareScene(const rt::Scene& scene, Translucency translucency) : scene_(scene), translucency_(translucency) {
    if (!scene.instances.empty()) throw std::runtime_error("the bare copy does not place mesh instances");
    device_ = rtcNewDevice("verbose=0");
    if (!device_) throw std::runtime_error("cannot create an Embree device");
    rtc_ = rtcNewScene(device_);
    rtcSetSceneBuildQuality(rtc_, RTC_BUILD_QUALITY_MEDIUM);  // rt's default
    for (const rt::TriangleMesh& mesh : scene.meshes) {
      if (mesh.triangles.empty()) continue;
      const rt::Material& m = scene.materials[mesh.material];
      if (m.cutout()) throw std::runtime_error("the bare copy has no cut-out meshes");
      RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
      rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, mesh.positions.data(), 0,
                                 sizeof(glm::vec3), mesh.positions.size());
      rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, mesh.triangles.data(), 0,
                                 sizeof(glm::uvec3), mesh.triangles.size());
      if (m.translucent() && translucency == Translucency::PassThrough)
        rtcSetGeometryOccludedFilterFunction(g, passThrough);
      commit(g);
    }
    addShapes<rt::Sphere>(scene.spheres);
    addShapes<rt::Cylinder>(scene.cylinders);
    addShapes<rt::Box>(scene.boxes);
    rtcCommitScene(rtc_);
    if (rtcGetDeviceError(device_) != RTC_ERROR_NONE) throw std::runtime_error("Embree failed to build the bare copy");
  }
  ~BareScene() {
    rtcReleaseScene(rtc_);
    rtcReleaseDevice(device_);
  }
  BareScene(const BareScene&) = delete;
  BareScene& operator=(const BareScene&) = delete;

  RTCScene scene() const { return rtc_; }

 private:
  template <class Shape>
  struct Shapes {
    const rt::Scene* scene;
    const std::vector<Shape>* shapes;
    std::vector<uint8_t> opaque;
  };

  // A translucent mesh: the shadow ray goes on through every hit.
  static void passThrough(const RTCFilterFunctionNArguments* args) {
    for (unsigned i = 0; i < args->N; ++i) args->valid[i] = 0;
  }

  template <class Shape>
  static rt::AnalyticHits roots(const Shapes<Shape>& s, unsigned prim, RTCRayN* ray, unsigned N, unsigned i) {
    const glm::vec3 o(RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i));
    const glm::vec3 d(RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i));
    return rt::intersectAnalytic((*s.shapes)[prim], *s.scene, o, d, RTCRayN_tnear(ray, N, i), RTCRayN_tfar(ray, N, i));
  }

  template <class Shape>
  static void bounds(const RTCBoundsFunctionArguments* args) {
    const auto& s = *static_cast<const Shapes<Shape>*>(args->geometryUserPtr);
    glm::vec3 lo, hi;
    rt::analyticBounds((*s.shapes)[args->primID], *s.scene, lo, hi);
    *args->bounds_o = RTCBounds{lo.x, lo.y, lo.z, 0.0f, hi.x, hi.y, hi.z, 0.0f};
  }

  template <class Shape>
  static void intersect(const RTCIntersectFunctionNArguments* args) {
    const auto& s = *static_cast<const Shapes<Shape>*>(args->geometryUserPtr);
    RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
    RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
    for (unsigned i = 0; i < args->N; ++i) {
      if (!args->valid[i]) continue;
      const rt::AnalyticHits h = roots(s, args->primID, ray, args->N, i);
      if (h.count == 0) continue;
      RTCRayN_tfar(ray, args->N, i) = h.t[0];
      RTCHitN_Ng_x(hit, args->N, i) = 0.0f;
      RTCHitN_Ng_y(hit, args->N, i) = 0.0f;
      RTCHitN_Ng_z(hit, args->N, i) = 1.0f;
      RTCHitN_u(hit, args->N, i) = float(h.part[0]);
      RTCHitN_v(hit, args->N, i) = 0.0f;
      RTCHitN_primID(hit, args->N, i) = args->primID;
      RTCHitN_geomID(hit, args->N, i) = args->geomID;
      RTCHitN_instID(hit, args->N, i, 0) = args->context->instID[0];
    }
  }

  template <class Shape>
  static void occluded(const RTCOccludedFunctionNArguments* args) {
    const auto& s = *static_cast<const Shapes<Shape>*>(args->geometryUserPtr);
    const bool opaque = s.opaque[args->primID];
    for (unsigned i = 0; i < args->N; ++i) {
      if (!args->valid[i]) continue;
      const int count = roots(s, args->primID, args->ray, args->N, i).count;
      asm volatile("" : : "r"(count));  // a translucent shape's roots are computed too, as rt does
      if (opaque && count > 0) RTCRayN_tfar(args->ray, args->N, i) = -kInf;
    }
  }

  template <class Shape>
  void addShapes(const std::vector<Shape>& shapes) {
    if (shapes.empty()) return;
    auto data = std::make_shared<Shapes<Shape>>(Shapes<Shape>{&scene_, &shapes, {}});
    for (const Shape& shape : shapes)
      data->opaque.push_back(translucency_ == Translucency::Blocks || !scene_.materials[shape.material].translucent());
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(g, unsigned(shapes.size()));
    rtcSetGeometryUserData(g, data.get());
    rtcSetGeometryBoundsFunction(g, bounds<Shape>, nullptr);
    rtcSetGeometryIntersectFunction(g, intersect<Shape>);
    rtcSetGeometryOccludedFunction(g, occluded<Shape>);
    commit(g);
    keep_.push_back(std::move(data));
  }

  void commit(RTCGeometry g) {
    rtcCommitGeometry(g);
    rtcAttachGeometry(rtc_, g);
    rtcReleaseGeometry(g);
  }

  const rt::Scene& scene_;
  Translucency translucency_;
  RTCDevice device_ = nullptr;
  RTCScene rtc_ = nullptr;
  std::vector<std::shared_ptr<void>> keep_;
};

// ---------------------------------------------------------------------------------------------
// Timing

struct Config {
  std::string kind;   // camera, shadow, shadow-camera, shadow-secondary, reflection, refraction, all
  std::string side;   // bare, rt
  std::string query;  // what is called
  int threads = 1;
  size_t rays = 0;    // per pass
  size_t chunks = 0;  // parallel_for items per pass (0: `whole` runs the pass)
  std::function<void(size_t)> chunk;
  std::function<size_t()> whole;  // one pass; returns the rays it traced
  int passes = 1;
  std::vector<double> mrays;     // per wall second
  std::vector<double> cpuMrays;  // per second of the process's CPU time (all its threads)
  std::string label() const { return side + " " + kind + " " + query + " " + std::to_string(threads) + "t"; }
};

Config makeConfig(std::string kind, std::string side, std::string query, int threads, size_t rays, size_t chunks) {
  Config c;
  c.kind = std::move(kind);
  c.side = std::move(side);
  c.query = std::move(query);
  c.threads = threads;
  c.rays = rays;
  c.chunks = chunks;
  return c;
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
  const auto start = Clock::now();
  for (int p = 0; p < c.passes; ++p) {
    if (c.whole) {
      c.rays = c.whole();
      continue;
    }
    tbb::parallel_for(tbb::blocked_range<size_t>(0, c.chunks), [&](const tbb::blocked_range<size_t>& r) {
      _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
      _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
      for (size_t i = r.begin(); i != r.end(); ++i) c.chunk(i);
    });
  }
  return {std::chrono::duration<double>(Clock::now() - start).count(), processCpuSeconds() - cpuStart};
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string loadAverage() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  if (!(f >> a >> b >> c)) return "?";
  return a + " " + b + " " + c;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// The kept, hand-written part of an existing report: from "## Profile" to the end.
std::string keptSection(const std::string& path) {
  std::ifstream f(path);
  if (!f) return "";
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  const size_t at = text.find("\n## Profile");
  return at == std::string::npos ? "" : text.substr(at + 1);
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parseOptions(argc, argv);
  try {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    std::vector<std::string> warnings;
    rt::Scene scene = rt::loadScene(opt.scene, warnings);
    for (const auto& w : warnings) std::fprintf(stderr, "rt_overhead_bench: warning: %s\n", w.c_str());
    const std::string loadBefore = loadAverage();
    const auto totalStart = Clock::now();

    rt::EmbreeOptions packetsOn, packetsOff;
    packetsOn.packets = true;
    packetsOff.packets = false;
    const rt::EmbreeIntersector rtOn(scene, packetsOn), rtOff(scene, packetsOff);
    const auto native = static_cast<RTCScene>(rtOn.nativeScene());
    const BareScene bare(scene, BareScene::Translucency::PassThrough);
    const BareScene bareOpaque(scene, BareScene::Translucency::Blocks);

    RecordingReport rec;
    const RecordedRays rays = recordRays(scene, rtOn, rec);
    const rt::RayCounters& rc = rec.renderCounts;
    const size_t perChunk = std::max<size_t>(1, scene.lights.size());
    size_t packets = 0;  // 16-wide packets rt cuts the batches into
    for (const Batch& b : rays.shadowBatches) packets += (b.count + kLanes - 1) / kLanes;
    const double fill = packets ? double(rays.shadowCamera.size()) / double(packets) : 0.0;
    std::printf("rt_overhead_bench: %s %dx%d: %zu camera, %zu shadow (%zu from camera hits in %zu batches (%s), "
                "%zu packets of 16 holding %.2f rays each; %zu deeper), %zu reflection, %zu refraction rays\n",
                scene.name.c_str(), scene.image.width, scene.image.height, rays.camera.size(), rays.shadow.size(),
                rays.shadowCamera.size(), rays.shadowBatches.size(),
                rec.batchesFromRender ? "rt::render's" : "per tile and light from the log", packets, fill,
                rays.shadowSecondary.size(),
                rays.reflection.size(), rays.refraction.size());
    std::printf("  log = traced rays bit for bit (%zu rays, %zu pixels); rt::render's rays %s%s\n", rec.calls, rec.pixels,
                rec.renderMatches ? "are the same multiset" : "DIFFER: ", rec.renderMismatch.c_str());
    std::fflush(stdout);

    // Per-ray results, written by every timed pass; compared after the warm-up.
    const size_t nc = rays.camera.size(), ns = rays.shadow.size(), nsc = rays.shadowCamera.size(),
                 nss = rays.shadowSecondary.size(), nrl = rays.reflection.size(), nrr = rays.refraction.size();
    struct PerThreadOut {
      std::vector<BareHit> bareCam1, bareCam16, bareCamCopy, bareRefl, bareRefr;
      std::vector<uint8_t> bareSh1, bareShCam1, bareShCam16, bareShDense, bareShSec, bareShOpaque, bareShCamOpaque;
      std::vector<rt::Hit> rtCam, rtCamOff, rtCamOn, rtRefl, rtRefr;
      std::vector<rt::Color> rtSh, rtShCamOn, rtShCamOff;
    };
    std::vector<std::unique_ptr<PerThreadOut>> outs;

    const auto chunksOf = [](size_t n, size_t per) { return (n + per - 1) / per; };
    std::vector<Config> configs;
    for (const int threads : opt.threads) {
      auto o = std::make_unique<PerThreadOut>();
      PerThreadOut& r = *o;
      r.bareCam1.resize(nc), r.bareCam16.resize(nc), r.bareCamCopy.resize(nc), r.bareRefl.resize(nrl), r.bareRefr.resize(nrr);
      r.bareSh1.resize(ns), r.bareShCam1.resize(nsc), r.bareShCam16.resize(nsc), r.bareShDense.resize(nsc), r.bareShSec.resize(nss);
      r.bareShOpaque.resize(ns), r.bareShCamOpaque.resize(nsc);
      r.rtCam.resize(nc), r.rtCamOff.resize(nc), r.rtCamOn.resize(nc), r.rtRefl.resize(nrl), r.rtRefr.resize(nrr);
      r.rtSh.resize(ns), r.rtShCamOn.resize(nsc), r.rtShCamOff.resize(nsc);
      outs.push_back(std::move(o));

      // Chunks of 256 rays over a vector.
      const auto rayChunks = [&](const std::string& kind, const std::string& side, const std::string& query,
                                 const std::vector<rt::Ray>& v, std::function<void(const rt::Ray*, size_t, size_t)> body) {
        Config c = makeConfig(kind, side, query, threads, v.size(), chunksOf(v.size(), kChunkRays));
        c.chunk = [&v, body](size_t i) {
          const size_t first = i * kChunkRays, n = std::min(kChunkRays, v.size() - first);
          body(v.data() + first, first, n);
        };
        configs.push_back(std::move(c));
      };
      // Chunks of a tile's camera-hit shadow batches (one per light).
      const auto batchChunks = [&](const std::string& side, const std::string& query,
                                   std::function<void(const Batch&)> body) {
        Config c = makeConfig("shadow-camera", side, query, threads, nsc, chunksOf(rays.shadowBatches.size(), perChunk));
        c.chunk = [&rays, body, perChunk](size_t i) {
          const size_t first = i * perChunk, end = std::min(first + perChunk, rays.shadowBatches.size());
          for (size_t b = first; b < end; ++b) body(rays.shadowBatches[b]);
        };
        configs.push_back(std::move(c));
      };

      // Bare Embree.
      rayChunks("camera", "bare", "rtcIntersect1 coherent", rays.camera, [&r, native](const rt::Ray* p, size_t f, size_t n) {
        bareIntersect1(native, p, n, RTC_INTERSECT_CONTEXT_FLAG_COHERENT, r.bareCam1.data() + f);
      });
      rayChunks("camera", "bare", "rtcIntersect16", rays.camera, [&r, native](const rt::Ray* p, size_t f, size_t n) {
        bareIntersect16(native, p, n, r.bareCam16.data() + f);
      });
      rayChunks("camera", "bare", "rtcIntersect1 coherent (copy)", rays.camera,
                [&r, &bare](const rt::Ray* p, size_t f, size_t n) {
                  bareIntersect1(bare.scene(), p, n, RTC_INTERSECT_CONTEXT_FLAG_COHERENT, r.bareCamCopy.data() + f);
                });
      rayChunks("shadow", "bare", "rtcOccluded1", rays.shadow, [&r, &bare](const rt::Ray* p, size_t f, size_t n) {
        bareOccluded1(bare.scene(), p, n, r.bareSh1.data() + f);
      });
      batchChunks("bare", "rtcOccluded1", [&r, &rays, &bare](const Batch& b) {
        bareOccluded1(bare.scene(), rays.shadowCamera.data() + b.first, b.count, r.bareShCam1.data() + b.first);
      });
      batchChunks("bare", "rtcOccluded16", [&r, &rays, &bare](const Batch& b) {
        bareOccluded16(bare.scene(), rays.shadowCamera.data() + b.first, b.count, r.bareShCam16.data() + b.first);
      });
      rayChunks("shadow-camera", "bare", "rtcOccluded16 dense", rays.shadowCamera,
                [&r, &bare](const rt::Ray* p, size_t f, size_t n) { bareOccluded16(bare.scene(), p, n, r.bareShDense.data() + f); });
      rayChunks("shadow", "bare", "rtcOccluded1 (glass blocks)", rays.shadow,
                [&r, &bareOpaque](const rt::Ray* p, size_t f, size_t n) {
                  bareOccluded1(bareOpaque.scene(), p, n, r.bareShOpaque.data() + f);
                });
      batchChunks("bare", "rtcOccluded16 (glass blocks)", [&r, &rays, &bareOpaque](const Batch& b) {
        bareOccluded16(bareOpaque.scene(), rays.shadowCamera.data() + b.first, b.count, r.bareShCamOpaque.data() + b.first);
      });
      rayChunks("shadow-secondary", "bare", "rtcOccluded1", rays.shadowSecondary,
                [&r, &bare](const rt::Ray* p, size_t f, size_t n) { bareOccluded1(bare.scene(), p, n, r.bareShSec.data() + f); });
      rayChunks("reflection", "bare", "rtcIntersect1", rays.reflection, [&r, native](const rt::Ray* p, size_t f, size_t n) {
        bareIntersect1(native, p, n, RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT, r.bareRefl.data() + f);
      });
      rayChunks("refraction", "bare", "rtcIntersect1", rays.refraction, [&r, native](const rt::Ray* p, size_t f, size_t n) {
        bareIntersect1(native, p, n, RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT, r.bareRefr.data() + f);
      });

      // rt through its Intersector.
      const auto single = [](const rt::Intersector& is, std::vector<rt::Hit>& out) {
        return [&is, &out](const rt::Ray* p, size_t f, size_t n) {
          for (size_t i = 0; i < n; ++i) {
            out[f + i] = rt::Hit{};
            is.intersect(p[i], out[f + i]);
          }
        };
      };
      rayChunks("camera", "rt", "intersect", rays.camera, single(rtOn, r.rtCam));
      rayChunks("camera", "rt", "intersectCoherent packets off", rays.camera, [&r, &rtOff](const rt::Ray* p, size_t f, size_t n) {
        rtOff.intersectCoherent(std::span(p, n), std::span(r.rtCamOff.data() + f, n));
      });
      rayChunks("camera", "rt", "intersectCoherent packets on", rays.camera, [&r, &rtOn](const rt::Ray* p, size_t f, size_t n) {
        rtOn.intersectCoherent(std::span(p, n), std::span(r.rtCamOn.data() + f, n));
      });
      rayChunks("shadow", "rt", "transmittance", rays.shadow, [&r, &rtOn](const rt::Ray* p, size_t f, size_t n) {
        for (size_t i = 0; i < n; ++i) r.rtSh[f + i] = rtOn.transmittance(p[i]);
      });
      batchChunks("rt", "transmittanceCoherent packets off", [&r, &rays, &rtOff](const Batch& b) {
        rtOff.transmittanceCoherent(std::span(rays.shadowCamera.data() + b.first, b.count),
                                    std::span(r.rtShCamOff.data() + b.first, b.count));
      });
      batchChunks("rt", "transmittanceCoherent packets on", [&r, &rays, &rtOn](const Batch& b) {
        rtOn.transmittanceCoherent(std::span(rays.shadowCamera.data() + b.first, b.count),
                                   std::span(r.rtShCamOn.data() + b.first, b.count));
      });
      rayChunks("reflection", "rt", "intersect", rays.reflection, single(rtOn, r.rtRefl));
      rayChunks("refraction", "rt", "intersect", rays.refraction, single(rtOn, r.rtRefr));
      for (const rt::EmbreeIntersector* is : {&rtOff, &rtOn}) {
        Config c = makeConfig("all", "rt", is == &rtOn ? "render packets on" : "render packets off", threads, 0, 0);
        c.whole = [&scene, is] { return size_t(rt::render(scene, *is).rays.traced()); };
        configs.push_back(std::move(c));
      }
    }
    // Each kind's bare and rt runs next to each other, so that a repetition's pair meets the same load.
    const auto kindOrder = [](const std::string& k) {
      const char* order[] = {"camera", "shadow", "shadow-camera", "shadow-secondary", "reflection", "refraction", "all"};
      return size_t(std::find(std::begin(order), std::end(order), k) - std::begin(order));
    };
    std::stable_sort(configs.begin(), configs.end(), [&](const Config& a, const Config& b) {
      return a.threads != b.threads ? a.threads < b.threads : kindOrder(a.kind) < kindOrder(b.kind);
    });
    if (!opt.only.empty())
      configs.erase(std::remove_if(configs.begin(), configs.end(),
                                   [&](const Config& c) { return c.label().find(opt.only) == std::string::npos; }),
                    configs.end());

    // Warm-up: one pass each, which sets the passes per run.
    for (Config& c : configs) {
      const double s = runOnce(c).wall;
      c.passes = int(std::clamp(std::ceil(opt.minSeconds / std::max(s, 1e-9)), 1.0, 100000.0));
    }

    // Checks on the first thread count's answers (every pass writes them).
    std::vector<std::string> checks;
    if (opt.only.empty()) {
      const PerThreadOut& r = *outs.front();
      const auto countIf = [](size_t n, auto pred) {
        size_t k = 0;
        for (size_t i = 0; i < n; ++i) k += size_t(pred(i));
        return k;
      };
      const auto sameHit = [](const BareHit& a, const BareHit& b) {
        return std::memcmp(&a.t, &b.t, 4) == 0 && a.geomID == b.geomID && a.primID == b.primID;
      };
      checks.push_back("bare rtcIntersect16 and rtcIntersect1 differ on " +
                       std::to_string(countIf(nc, [&](size_t i) { return !sameHit(r.bareCam1[i], r.bareCam16[i]); })) +
                       " of " + std::to_string(nc) + " camera rays (t, geomID, primID)");
      checks.push_back("the bare copy and rt's RTCScene differ on " +
                       std::to_string(countIf(nc, [&](size_t i) { return !sameHit(r.bareCam1[i], r.bareCamCopy[i]); })) +
                       " of " + std::to_string(nc) + " camera rays");
      // rt's hit against bare: a BVH hit must be bare's (same t); a plane hit must lie before bare's.
      const auto disagree = [](const std::vector<BareHit>& b, const std::vector<rt::Hit>& h, size_t& planes) {
        size_t bad = 0;
        planes = 0;
        for (size_t i = 0; i < b.size(); ++i) {
          if (h[i].kind == rt::ShapeKind::Plane) {
            ++planes;
            bad += size_t(!(h[i].t <= b[i].t));
          } else {
            bad += size_t(h[i].found() != (b[i].geomID != RTC_INVALID_GEOMETRY_ID) || (h[i].found() && h[i].t != b[i].t));
          }
        }
        return bad;
      };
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
        checks.push_back(std::string(p.what) + ": rt and bare disagree on " + std::to_string(bad) + " of " +
                         std::to_string(p.b.size()) + " rays (" + std::to_string(planes) + " rt hits on the plane, which bare Embree lacks)");
      }
      const auto shadowCheck = [&](const char* what, const std::vector<uint8_t>& b, const std::vector<rt::Color>& t) {
        size_t bareOnly = 0, rtOnly = 0, blocked = 0;
        for (size_t i = 0; i < b.size(); ++i) {
          const bool rtBlocked = t[i].x == 0.0f && t[i].y == 0.0f && t[i].z == 0.0f;
          blocked += size_t(rtBlocked);
          bareOnly += size_t(b[i] && !rtBlocked);
          rtOnly += size_t(rtBlocked && !b[i]);
        }
        checks.push_back(std::string(what) + ": rt blocks " + std::to_string(blocked) + " of " + std::to_string(b.size()) +
                         "; blocked by bare only: " + std::to_string(bareOnly) + ", by rt only: " + std::to_string(rtOnly) +
                         " (the plane, outside bare Embree)");
      };
      shadowCheck("shadow transmittance()", r.bareSh1, r.rtSh);
      shadowCheck("camera-hit shadow, packets on", r.bareShCam16, r.rtShCamOn);
      shadowCheck("camera-hit shadow, packets off", r.bareShCam1, r.rtShCamOff);
      checks.push_back("bare rtcOccluded16 per batch, dense and rtcOccluded1 differ on " +
                       std::to_string(countIf(nsc, [&](size_t i) {
                         return r.bareShCam16[i] != r.bareShCam1[i] || r.bareShDense[i] != r.bareShCam1[i];
                       })) + " camera-hit shadow rays");
      checks.push_back("plain any-hit (glass blocks) blocks " +
                       std::to_string(countIf(ns, [&](size_t i) { return r.bareShOpaque[i] != 0; })) + " of " +
                       std::to_string(ns) + " shadow rays, " +
                       std::to_string(countIf(nsc, [&](size_t i) { return r.bareShCamOpaque[i] != 0; })) + " of " +
                       std::to_string(nsc) + " camera-hit ones");
      size_t transDiff = 0;
      for (size_t i = 0; i < nsc; ++i) transDiff += size_t(r.rtShCamOn[i] != r.rtShCamOff[i]);
      checks.push_back("rt transmittanceCoherent packets on and off differ on " + std::to_string(transDiff) + " rays");
      for (const auto& c : checks) std::printf("  check: %s\n", c.c_str());
    }
    std::fflush(stdout);

    for (int rep = 0; rep < opt.reps; ++rep) {
      for (size_t j = 0; j < configs.size(); ++j) {
        Config& c = configs[(j + size_t(rep)) % configs.size()];
        const Timing s = runOnce(c);
        c.mrays.push_back(double(c.rays) * double(c.passes) / s.wall * 1e-6);
        c.cpuMrays.push_back(double(c.rays) * double(c.passes) / s.cpu * 1e-6);
      }
      std::printf("  repetition %d of %d done\n", rep + 1, opt.reps);
      std::fflush(stdout);
    }

    const fs::path outDir = fs::path(opt.out).parent_path();
    if (!outDir.empty()) fs::create_directories(outDir);
    std::ofstream csv(opt.out);
    if (!csv) throw std::runtime_error("cannot write " + opt.out);
    csv << "kind,side,query,threads,rays,mrays_median,mrays_min,mrays_max,cpu_mrays_median,passes,repetitions\n";
    for (const Config& c : configs) {
      csv << c.kind << ',' << c.side << ',' << c.query << ',' << c.threads << ',' << c.rays << ','
          << fmt("%.4g", median(c.mrays)) << ',' << fmt("%.4g", *std::min_element(c.mrays.begin(), c.mrays.end())) << ','
          << fmt("%.4g", *std::max_element(c.mrays.begin(), c.mrays.end())) << ',' << fmt("%.4g", median(c.cpuMrays))
          << ',' << c.passes << ',' << c.mrays.size()
          << '\n';
      std::printf("  %-62s %9.2f Mrays/s (min %.2f, max %.2f), %zu rays x %d passes\n", c.label().c_str(),
                  median(c.mrays), *std::min_element(c.mrays.begin(), c.mrays.end()),
                  *std::max_element(c.mrays.begin(), c.mrays.end()), c.rays, c.passes);
    }
    csv.close();
    if (!csv) throw std::runtime_error("cannot write " + opt.out);
    if (!opt.only.empty()) return 0;  // a profiling run: no report

    bool cpu = false;  // rates per wall second, or per CPU second
    const auto find = [&](const std::string& kind, const std::string& side, const std::string& query,
                          int threads) -> const Config* {
      for (const Config& c : configs)
        if (c.kind == kind && c.side == side && c.query == query && c.threads == threads) return &c;
      return nullptr;
    };
    const auto samples = [&](const Config* c) -> const std::vector<double>& { return cpu ? c->cpuMrays : c->mrays; };
    const auto rate = [&](const std::string& kind, const std::string& side, const std::string& query, int threads) {
      const Config* c = find(kind, side, query, threads);
      return c ? median(samples(c)) : std::nan("");
    };
    // rt/bare: the median over repetitions of the ratio of the two runs of one repetition (run one
    // after the other, so that both meet the same load on the machine).
    const auto ratio = [&](const std::string& kind, const std::string& rtQuery, const std::string& bareKind,
                           const std::string& bareQuery, int threads) {
      const Config* r = find(kind, "rt", rtQuery, threads);
      const Config* b = find(bareKind, "bare", bareQuery, threads);
      if (!r || !b) return std::nan("");
      std::vector<double> q;
      for (size_t i = 0; i < samples(r).size(); ++i) q.push_back(samples(r)[i] / samples(b)[i]);
      return median(q);
    };
    const double total = double(rays.total());
    // Bare Embree on the render's mix: total rays over the sum of per-kind bare times, from the
    // repetition's runs (rep ≥ 0) or from the medians (rep < 0).
    const auto bareMix = [&](int t, bool packets, int rep) {
      const auto r = [&](const std::string& kind, const std::string& query) {
        const Config* c = find(kind, "bare", query, t);
        return rep < 0 ? median(samples(c)) : samples(c)[size_t(rep)];
      };
      double seconds = 0.0;  // per 1e6 rays of rate
      // A kind the scene does not trace adds nothing (its rate, 0 rays over 0 s, is NaN).
      const auto add = [&](size_t rays, const std::string& kind, const std::string& query) {
        if (rays > 0) seconds += double(rays) / r(kind, query);
      };
      add(nc, "camera", packets ? "rtcIntersect16" : "rtcIntersect1 coherent");
      if (packets) {
        add(nsc, "shadow-camera", "rtcOccluded16");
        add(nss, "shadow-secondary", "rtcOccluded1");
      } else {
        add(ns, "shadow", "rtcOccluded1");
      }
      add(nrl, "reflection", "rtcIntersect1");
      add(nrr, "refraction", "rtcIntersect1");
      return total / seconds;
    };
    const auto mixRatio = [&](int t, bool packets) {
      const Config* render = find("all", "rt", packets ? "render packets on" : "render packets off", t);
      std::vector<double> q;
      for (size_t i = 0; i < samples(render).size(); ++i) q.push_back(samples(render)[i] / bareMix(t, packets, int(i)));
      return median(q);
    };

    std::ostringstream md;
    md << "# Overhead against bare Embree: " << fs::path(opt.scene).filename().string() << "\n\n"
       << "Written by `rt_overhead_bench` (bench/overhead_bench.cpp; its header says how every figure is taken).\n\n"
       << "- Scene: " << fs::path(opt.scene).filename().string() << " at " << scene.image.width << "×"
       << scene.image.height << "; the rays of one render: " << nc << " camera, " << ns << " shadow (" << nsc
       << " from camera hits, in " << rays.shadowBatches.size() << " batches of one tile and one light"
       << (rec.batchesFromRender ? ", taken from rt::render's transmittanceCoherent calls"
                                 : ", built from the log (rt::render made no transmittanceCoherent call)")
       << ", cut into " << packets << " packets of 16 lanes holding " << fmt("%.2f", fill) << " rays each; " << nss << " from deeper hits), " << nrl << " reflection, " << nrr
       << " refraction; " << rays.total() << " in all.\n"
       << "- Recorded on one thread through WhittedIntegrator::setRayLog, pixel centres tile by tile (16×16) in 4×4 "
       << "blocks. The log equals the rays the intersector was asked to trace, bit for bit (origin, direction, tMax: "
       << "1 for shadow rays to point lights, ∞ otherwise) for all " << rec.calls << " rays; rt::render on one thread "
       << (rec.renderMatches ? "traces the same multiset of rays (per query) and the same counts per kind"
                             : "DIFFERS: " + rec.renderMismatch)
       << " (render counters: " << rc.camera << " camera, " << rc.shadow << " shadow, " << rc.reflection
       << " reflection, " << rc.refraction << " refraction).\n"
       << "- Bare closest hit: rtcIntersect1/16 on rt's own RTCScene (nativeScene()), whose closest-hit callbacks do "
          "not read the context. Bare occlusion: on a copy of the geometry without filters (rt's scene has an occlusion "
          "filter on translucent geometry, in whitted.json the sphere user geometry for the glass sphere, that casts "
          "the context to rt's private shadow context: a plain context there would crash). The copy shares the mesh arrays and intersects the spheres with "
          "rt's own routine; its occluded callback computes the roots of every sphere it is offered, blocks on an opaque "
          "one's and passes over the glass, so it answers blocked/unblocked as rt does, with the same sphere tests and "
          "without rt's filter calls and transmittance product. Rows marked (glass blocks) use a second copy where every "
          "surface is opaque: plain any-hit, as a bare Embree user would trace shadows without translucency. Row "
          "`camera, rtcIntersect1 coherent (copy)` traces the camera rays through the copy, to set beside rt's scene. Neither bare path sees the scene's planes (whitted.json's floor), "
          "which rt tests beside Embree in double precision: that test is part of rt's overhead.\n"
       << "- Rays are converted from rt::Ray in the bare timed loops too. Rates: medians of " << opt.reps
       << " interleaved repetitions, each run ≥ " << opt.minSeconds << " s, a kind's bare and rt runs next to each "
          "other; rt/bare: the median over repetitions of the ratio within a repetition (the whole-render ratio against "
          "the repetition's bare mix). Machine: "
       << std::thread::hardware_concurrency() << " hardware threads; load average before / after: " << loadBefore
       << " / " << loadAverage() << " (shared: compare ratios within this run).\n\n";

    const std::vector<int>& T = opt.threads;
    md << "## Mrays/s per kind\n\n| kind | rays | bare | rt |";
    for (int t : T) md << " bare " << t << "t | rt " << t << "t | rt/bare " << t << "t |";
    md << "\n|---|---|---|---|";
    for (size_t i = 0; i < T.size(); ++i) md << "---|---|---|";
    md << "\n";
    struct Row {
      const char* kind;
      size_t rays;
      const char* bareQuery;
      const char* rtQuery;
      const char* rtKind;
    };
    const Row rows[] = {
        {"camera", nc, "rtcIntersect1 coherent", "intersectCoherent packets off", "camera"},
        {"camera", nc, "rtcIntersect1 coherent", "intersect", "camera"},
        {"camera", nc, "rtcIntersect16", "intersectCoherent packets on", "camera"},
        {"camera", nc, "rtcIntersect1 coherent (copy)", "", "camera"},
        {"shadow", ns, "rtcOccluded1", "transmittance", "shadow"},
        {"shadow", ns, "rtcOccluded1 (glass blocks)", "transmittance", "shadow"},
        {"shadow-camera", nsc, "rtcOccluded1", "transmittanceCoherent packets off", "shadow-camera"},
        {"shadow-camera", nsc, "rtcOccluded16", "transmittanceCoherent packets on", "shadow-camera"},
        {"shadow-camera", nsc, "rtcOccluded16 dense", "transmittanceCoherent packets on", "shadow-camera"},
        {"shadow-camera", nsc, "rtcOccluded16 (glass blocks)", "transmittanceCoherent packets on", "shadow-camera"},
        {"shadow-secondary", nss, "rtcOccluded1", "", "shadow-secondary"},
        {"reflection", nrl, "rtcIntersect1", "intersect", "reflection"},
        {"refraction", nrr, "rtcIntersect1", "intersect", "refraction"},
    };
    for (const Row& row : rows) {
      if (row.rays == 0) continue;  // a kind the scene does not trace
      md << "| " << row.kind << " | " << row.rays << " | " << row.bareQuery << " | " << (*row.rtQuery ? row.rtQuery : "–")
         << " |";
      for (int t : T) {
        const double b = rate(row.kind, "bare", row.bareQuery, t);
        const double r = *row.rtQuery ? rate(row.rtKind, "rt", row.rtQuery, t) : std::nan("");
        const double q = *row.rtQuery ? ratio(row.rtKind, row.rtQuery, row.kind, row.bareQuery, t) : std::nan("");
        md << ' ' << fmt("%.2f", b) << " | " << (std::isnan(r) ? "–" : fmt("%.2f", r)) << " | "
           << (std::isnan(q) ? "–" : fmt("%.0f%%", 100.0 * q)) << " |";
      }
      md << "\n";
    }
    md << "\n## Whole render against bare Embree on the same mix\n\n"
       << "rt::render's Mrays/s (all its rays, shading included) against bare Embree's throughput on the same rays "
          "(total rays / Σ per-kind bare time, no shading). Goal: ≥ 70%.\n\n| rt | bare mix |";
    for (int t : T) md << " bare " << t << "t | rt " << t << "t | rt/bare " << t << "t |";
    md << "\n|---|---|";
    for (size_t i = 0; i < T.size(); ++i) md << "---|---|---|";
    md << "\n";
    for (const bool packets : {false, true}) {
      md << "| render packets " << (packets ? "on" : "off") << " | "
         << (packets ? "rtcIntersect16 camera, rtcOccluded16 camera-hit shadow batches, single for the rest"
                     : "rtcIntersect1 / rtcOccluded1 for every ray")
         << " |";
      for (int t : T) {
        const double b = bareMix(t, packets, -1), r = rate("all", "rt", packets ? "render packets on" : "render packets off", t);
        md << ' ' << fmt("%.2f", b) << " | " << fmt("%.2f", r) << " | " << fmt("%.0f%%", 100.0 * mixRatio(t, packets)) << " |";
      }
      md << "\n";
    }
    md << "\n4×4-block camera packets, rt intersectCoherent (packets on) against bare rtcIntersect16 (goal ≥ 80%):";
    for (int t : T)
      md << ' ' << t << "t " << fmt("%.0f%%", 100.0 * ratio("camera", "intersectCoherent packets on", "camera", "rtcIntersect16", t))
         << (t == T.back() ? "." : ";");
    md << "\n\n## The same ratios by CPU time\n\n"
       << "Rays per second of the process's CPU time (all threads; at 2 threads it includes TBB workers' idle "
          "spinning), which other processes on the machine disturb less than wall time.\n\n| kind | bare | rt |";
    for (int t : T) md << " rt/bare " << t << "t |";
    md << "\n|---|---|---|";
    for (size_t i = 0; i < T.size(); ++i) md << "---|";
    md << "\n";
    cpu = true;
    for (const Row& row : rows) {
      if (!*row.rtQuery || row.rays == 0) continue;
      md << "| " << row.kind << " | " << row.bareQuery << " | " << row.rtQuery << " |";
      for (int t : T) md << ' ' << fmt("%.0f%%", 100.0 * ratio(row.rtKind, row.rtQuery, row.kind, row.bareQuery, t)) << " |";
      md << "\n";
    }
    for (const bool packets : {false, true}) {
      md << "| all | bare mix, " << (packets ? "packets" : "single") << " | render packets " << (packets ? "on" : "off") << " |";
      for (int t : T)
        md << ' ' << fmt("%.0f%%", 100.0 * mixRatio(t, packets)) << " |";
      md << "\n";
    }
    cpu = false;
    md << "\n## Checks\n\n";
    for (const auto& c : checks) md << "- " << c << "\n";
    const double seconds = std::chrono::duration<double>(Clock::now() - totalStart).count();
    md << "\nTotal run time " << fmt("%.0f", seconds) << " s. Raw figures (median, min, max, passes): "
       << fs::path(opt.out).filename().string() << ".\n";
    const std::string kept = keptSection(opt.md);
    if (!kept.empty()) md << "\n" << kept;
    std::ofstream mdFile(opt.md);
    mdFile << md.str();
    mdFile.close();
    if (!mdFile) throw std::runtime_error("cannot write " + opt.md);
    std::printf("wrote %s and %s in %.0f s\n", opt.out.c_str(), opt.md.c_str(), seconds);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rt_overhead_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
