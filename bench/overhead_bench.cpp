// rt_overhead_bench: rt's overhead over bare Embree on the rays of one render.
//
// Exactly the rays one render of a scene traces (default scenes/whitted.json at its own size,
// 640×480).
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
//    transmittanceCoherent calls (one per tile and light; rt cuts each into packets of 16 in
//    order), checked to be the log's depth-0 shadow rays. A renderer that makes no such call
//    (before the packet code) gets the same batches built from the log: per tile and light, in
//    pixel order.
//
// 2. Bare Embree, no shading, the rays converted from rt's Ray in the timed loop (tnear 0, mask
//    −1, a fresh context per query):
//    - closest hit on rt's own committed RTCScene (EmbreeIntersector::nativeScene()): rtcIntersect1
//      (context COHERENT for camera rays, INCOHERENT for reflection and refraction) and
//      rtcIntersect16 on each 4×4 block (COHERENT). Safe: the closest-hit callbacks of rt's scene
//      (analytic shapes; cut-out filters on meshes) read only their geometry's user data and the
//      context's instID.
//    - occlusion on a bare copy of the same geometry: rt's occluded callback on its translucent
//      analytic shapes (here the glass sphere) and the occlusion filter on its translucent meshes
//      read rt's private shadow context; a plain RTCIntersectContext there is undefined behaviour.
//      The copy, on a device of its own and with the same build quality, shares the meshes' vertex
//      and index arrays, and puts the analytic shapes in user geometry whose callbacks call rt's
//      own routine (rt::intersectAnalytic, rt::analyticBounds); there is no filter on them: the
//      occluded callback computes a shape's roots and counts a root of an opaque shape as
//      occlusion, a translucent one's as nothing (rt records it as a crossing and goes on); a
//      translucent mesh rejects every hit in a context-free filter. So bare answers blocked/not as
//      rt does, with the same primitive tests, without rt's crossing records and transmittance
//      product. A second copy makes every surface opaque (a plain any-hit query; the glass then
//      blocks): the price of translucent shadows in bare Embree. rtcOccluded1 (INCOHERENT, as rt's
//      transmittance) on every shadow ray, and rtcOccluded16 (INCOHERENT, as rt's shadow packets)
//      on the renderer's batches of camera-hit shadow rays, 16 consecutive rays a packet (and, for
//      comparison, on the same rays in dense groups of 16 across batch boundaries). The copy's
//      rtcIntersect1 camera rate is timed next to nativeScene's, as a check that the copy is no
//      cheaper to traverse.
//    Planes are not in Embree's BVH in rt (it tests them beside it, in double): bare Embree does
//    not see the floor, and that test is part of the overhead measured.
//
// 3. rt through its Intersector on the same rays: intersect() per ray, intersectCoherent() per
//    tile (256 rays) with EmbreeOptions::packets on and off, transmittance() per ray,
//    transmittanceCoherent() per batch with packets on and off; and rt::render over the whole image
//    with packets on and off (Mrays/s over RayCounters::traced(), wall time of the call).
//
// 4. The ceiling (overhead_ceiling.h), the headline: the whole rt::render of step 1 is recorded as
//    its calls in order (each call's rays, whether it was a batch, rt's answers; each
//    intersectCoherent call, a tile's camera rays, begins a tile) and replayed on bare Embree over
//    geometry fixed as rt traced it at commit 8995596, planes included, a tile per parallel_for
//    item. Its answers must equal rt's on every ray (a check); rt::render with packets on is set
//    against it, paired per repetition, with rt's own ns per ray (rt's minus the ceiling's).
//
// Every configuration at each thread count (tbb::global_control; rays in chunks of 256 rays, or of
// one tile's shadow batches, by tbb::parallel_for; FTZ/DAZ set at the start of each task). Each run
// repeats its pass until it lasts --min-seconds; repetitions are interleaved (every repetition runs
// every configuration, a kind's bare and rt runs next to each other, the starting one rotating).
// Rates are medians over the repetitions, per wall second and per second of the process's CPU time;
// rt/bare is the median over repetitions of the ratio within one repetition.
//
// Bare throughput on the render's mix: total rays / Σ_kind (rays of the kind / bare rate). The
// single mix takes rtcIntersect1 and rtcOccluded1 for every ray; the packet mix takes
// rtcIntersect16 for camera rays, rtcOccluded16 for the camera-hit shadow batches and single rays
// for the rest, as rt does. Writes FILE.csv (one row per configuration and thread count) and
// FILE.md, every figure of it from this run (the file is rewritten whole); every ratio carries a
// bootstrap 95% interval of its median (bench_stats.h).
//
// The files: overhead_record.cpp records the rays (1), overhead_bare.h/.cpp is bare Embree and its
// copy of the scene (2), overhead_ceiling.h/.cpp the ceiling (4), overhead_runs.cpp builds, times
// and checks the configurations (2, 3, 4), and overhead_report.cpp writes FILE.csv and FILE.md.
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <embree3/rtcore.h>

#include "bench_cli.h"
#include "bench_report.h"
#include "embree_intersector.h"
#include "overhead.h"
#include "overhead_bare.h"
#include "overhead_ceiling.h"
#include "overhead_record.h"
#include "overhead_report.h"
#include "overhead_runs.h"
#include "scene_loader.h"

namespace overhead {

namespace {

Options parseOptions(int argc, char** argv) {
  Options o;
  bench::CommandLine cli(
      "rt_overhead_bench",
      "rt's overhead over bare Embree, on exactly the rays one render of a scene traces.");
  cli.text("--scene", o.scene, "The scene (one stratified sample per pixel)", "FILE.json");
  cli.text("--out", o.out, "The CSV to write", "FILE.csv");
  cli.checked("--md", "The markdown report to write (rewritten whole)", "FILE.md",
              "beside --out, .md", "", [&o](const std::string& v) {
                o.md = v;
                return true;
              });
  cli.number("--reps", o.reps, 1, 100, "--reps wants an integer from 1 to 100",
             "Timed repetitions");
  cli.number("--min-seconds", o.minSeconds, 0, 60, "--min-seconds wants seconds from 0 to 60",
             "Each run repeats its pass until it lasts this long", "S");
  cli.list<int>(
      "--threads", o.threads, "--threads wants counts from 1 to 256",
      [](const std::string& item) -> std::optional<int> {
        const auto v = bench::numberIn(item, 1, 256);
        if (!v) return std::nullopt;
        return int(*v);
      },
      "Thread counts to run every configuration at");
  cli.text(
      "--only", o.only,
      "Run only the configurations whose label contains this, and write no report (profiling)");
  cli.parse(argc, argv);
  if (o.md.empty()) o.md = bench::besidePath(o.out, ".md");
  return o;
}

// The counts of the rays as recorded, printed.
void printRecording(const rt::Scene& scene, const RecordedRays& rays, const RecordingReport& rec,
                    size_t packets, double fill) {
  std::printf(
      "rt_overhead_bench: %s %dx%d: %zu camera, %zu shadow (%zu from camera hits in %zu batches "
      "(%s), "
      "%zu packets of 16 holding %.2f rays each; %zu deeper), %zu reflection, %zu refraction "
      "rays\n",
      scene.name.c_str(), scene.image.width, scene.image.height, rays.camera.size(),
      rays.shadow.size(), rays.shadowCamera.size(), rays.shadowBatches.size(),
      rec.batchesFromRender ? "rt::render's" : "per tile and light from the log", packets, fill,
      rays.shadowSecondary.size(), rays.reflection.size(), rays.refraction.size());
  std::printf("  log = traced rays bit for bit (%zu rays, %zu pixels); rt::render's rays %s%s\n",
              rec.calls, rec.pixels,
              rec.renderMatches ? "are the same multiset" : "DIFFER: ", rec.renderMismatch.c_str());
  std::fflush(stdout);
}

int run(const Options& opt) {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
  std::vector<std::string> warnings;
  rt::Scene scene = rt::loadScene(opt.scene, warnings);
  for (const auto& w : warnings)
    std::fprintf(stderr, "rt_overhead_bench: warning: %s\n", w.c_str());
  const std::string loadBefore = bench::loadAverage();
  const auto totalStart = bench::Clock::now();

  rt::EmbreeOptions packetsOn, packetsOff;
  packetsOn.packets = true;
  packetsOff.packets = false;
  const rt::EmbreeIntersector rtOn(scene, packetsOn), rtOff(scene, packetsOff);
  const BareScene bare(scene, BareScene::Translucency::PassThrough);
  const BareScene bareOpaque(scene, BareScene::Translucency::Blocks);
  const Ceiling ceiling(scene);
  const Subjects subjects{scene, rtOn,       rtOff,  static_cast<RTCScene>(rtOn.nativeScene()),
                          bare,  bareOpaque, ceiling};

  RecordingReport rec;
  const RecordedRays rays = recordRays(scene, rtOn, rec);
  size_t packets = 0;  // 16-wide packets rt cuts the batches into
  for (const Batch& b : rays.shadowBatches) packets += (b.count + kLanes - 1) / kLanes;
  const double fill = packets ? double(rays.shadowCamera.size()) / double(packets) : 0.0;
  printRecording(scene, rays, rec, packets, fill);

  std::vector<std::unique_ptr<Answers>> answers;
  std::vector<Config> configs = makeConfigs(opt, subjects, rays, answers);
  warmUp(configs, opt.minSeconds);
  // Checks on the first thread count's answers (every pass writes them).
  std::vector<std::string> checks;
  if (opt.only.empty()) {
    checks = checkAnswers(*answers.front(), rays);
    for (const auto& c : checks) std::printf("  check: %s\n", c.c_str());
  }
  std::fflush(stdout);
  timeRepetitions(configs, opt.reps);

  writeCsv(opt, configs);
  if (!opt.only.empty()) return 0;  // a profiling run: no report
  const double seconds = writeMarkdown(
      opt, configs, {scene, rays, rec, packets, fill, loadBefore, totalStart, std::move(checks)});
  std::printf("wrote %s and %s in %.0f s\n", opt.out.c_str(), opt.md.c_str(), seconds);
  return 0;
}

}  // namespace

}  // namespace overhead

int main(int argc, char** argv) {
  const overhead::Options opt = overhead::parseOptions(argc, argv);
  try {
    return overhead::run(opt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rt_overhead_bench: %s\n", e.what());
    return 1;
  }
}
