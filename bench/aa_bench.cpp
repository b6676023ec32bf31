// aa_bench: what antialiasing costs against what it buys, on the default scene.
//
// Render time and image error, versus a 16×16-sample stratified reference, for stratified sampling
// at several spp and adaptive supersampling at several thresholds (aa_depth 3, and a deeper
// aa_depth 5 at two of them). Writes one CSV row per method and prints a summary.
//
//   aa_bench [--out FILE.csv] [--reps N] [--size WxH] [--scene FILE.json] [--max-spp N]
//
// Beside FILE.csv goes FILE.meta.json: scene, resolution, reference and repetitions, for the plot.
//
// Times are wall-clock seconds of rt::render alone (no scene load, no BVH build), on all threads.
// Methods are run round-robin within each repetition, the starting method rotating, so that
// machine noise falls on all of them alike; median, minimum and maximum over the repetitions.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "bench_cli.h"
#include "bench_images.h"
#include "bench_report.h"
#include "bench_stats.h"
#include "embree_intersector.h"
#include "image_output.h"
#include "renderer.h"
#include "scene_loader.h"

namespace {

struct Method {
  rt::Antialiasing aa = rt::Antialiasing::Stratified;
  int spp = 1;
  float threshold = 0.3f;
  int depth = 3;
};

struct Measured {
  Method method;
  rt::Framebuffer image;  // of the first timed run; later runs are checked against it
  double cameraRaysPerPixel = 0.0;
  std::vector<double> seconds;
  bool deterministic = true;
};

struct Options {
  std::string out = RT_SOURCE_DIR "/bench/results/aa.csv";
  std::string scene = RT_SOURCE_DIR "/scenes/whitted.json";
  int reps = 7;
  int width = 320, height = 240;
  int maxSpp = 64;
  int referenceSpp = 256;
};

Options parseOptions(int argc, char** argv) {
  Options o;
  bench::CommandLine cli(
      "aa_bench",
      "Antialiasing cost against image error on one scene: stratified and adaptive "
      "sampling against a 256-spp stratified reference.");
  cli.text("--out", o.out, "The CSV to write; FILE.meta.json goes beside it", "FILE.csv");
  cli.integer("--reps", o.reps, 1, 100000, "--reps wants a positive integer",
              "Timed repetitions of every method");
  cli.size("--size", o.width, o.height, 1, 8192, 1, "--size wants WxH, e.g. 320x240", "Image size");
  cli.text("--scene", o.scene, "The scene to render", "FILE.json");
  cli.integer("--max-spp", o.maxSpp, 1, 100000, "--max-spp wants a positive integer",
              "The largest stratified spp timed (1, 4, 16, ... up to it)");
  cli.parse(argc, argv);
  return o;
}

void apply(rt::Scene& scene, const Method& m) {
  scene.image.aa = m.aa;
  scene.image.spp = m.spp;
  scene.image.aaThreshold = m.threshold;
  scene.image.aaDepth = m.depth;
}

std::string methodName(const Method& m) {
  return m.aa == rt::Antialiasing::Stratified ? "stratified" : "adaptive";
}

// The CSV's `parameter` column: what spp_or_threshold means for this method.
std::string parameterName(const Method& m) {
  return m.aa == rt::Antialiasing::Stratified
             ? "spp"
             : "threshold (aa_depth " + std::to_string(m.depth) + ")";
}

double parameterValue(const Method& m) {
  return m.aa == rt::Antialiasing::Stratified ? double(m.spp) : double(m.threshold);
}

// The scene path as given, or relative to the source tree when inside it.
std::string displayPath(const std::string& path) {
  const std::string root = RT_SOURCE_DIR "/";
  return path.rfind(root, 0) == 0 ? path.substr(root.size()) : path;
}

// FILE.csv -> FILE.meta.json (or FILE.meta.json appended when there is no .csv).
std::string metaPath(const std::string& csvPath) {
  const std::string ext = ".csv";
  const bool hasExt = csvPath.size() >= ext.size() &&
                      csvPath.compare(csvPath.size() - ext.size(), ext.size(), ext) == 0;
  return (hasExt ? csvPath.substr(0, csvPath.size() - ext.size()) : csvPath) + ".meta.json";
}

void writeMeta(const Options& o, double referenceSeconds) {
  const std::string path = metaPath(o.out);
  std::ofstream meta(path);
  char ref[64];
  std::snprintf(ref, sizeof ref, "%.3f", referenceSeconds);
  meta << "{\n"
       << "  \"scene\": " << bench::jsonString(displayPath(o.scene)) << ",\n"
       << "  \"width\": " << o.width << ",\n"
       << "  \"height\": " << o.height << ",\n"
       << "  \"reference\": \"stratified\",\n"
       << "  \"reference_spp\": " << o.referenceSpp << ",\n"
       << "  \"reference_seconds\": " << ref << ",\n"
       << "  \"repetitions\": " << o.reps << ",\n"
       << "  \"hardware_threads\": " << std::thread::hardware_concurrency() << "\n"
       << "}\n";
  meta.close();
  if (!meta) throw std::runtime_error("cannot write " + path);
}

// Wall-clock seconds of one rt::render of `scene` with `m`'s settings.
double timedRender(rt::Scene& scene, const rt::Intersector& intersector, const Method& m,
                   rt::RenderResult& out) {
  apply(scene, m);
  const auto start = bench::Clock::now();
  out = rt::render(scene, intersector);
  return bench::secondsSince(start);
}

// Stratified at 1, 4, 16, ... spp up to --max-spp; adaptive at halving thresholds (aa_depth 3),
// and at two of them with aa_depth 5.
std::vector<Method> methodsToTime(const Options& opt) {
  std::vector<Method> methods;
  for (int spp = 1; spp <= opt.maxSpp; spp *= 4)
    methods.push_back({rt::Antialiasing::Stratified, spp, 0.3f, 3});
  // Thresholds halve from 0.6 down to about one 8-bit step (1/255 ≈ 0.0039) of one channel.
  for (float t = 0.6f; t > 0.004f; t *= 0.5f)
    methods.push_back({rt::Antialiasing::Adaptive, 1, t, 3});
  // A deeper split at two of those thresholds: tells a depth limit from a detection limit.
  for (float t : {0.3f, 0.0375f}) methods.push_back({rt::Antialiasing::Adaptive, 1, t, 5});
  return methods;
}

// One untimed warm-up pass (page faults, thread pool start-up, caches), which also gives each
// method's image and ray count, then the interleaved timed repetitions: renders are deterministic,
// checked on every timed run.
std::vector<Measured> measure(rt::Scene& scene, const rt::Intersector& intersector,
                              const Options& opt) {
  const double pixels = double(opt.width) * double(opt.height);
  std::vector<Measured> measured;
  for (const Method& m : methodsToTime(opt)) measured.push_back({m, {}, 0.0, {}, true});
  rt::RenderResult result;
  for (Measured& r : measured) {
    timedRender(scene, intersector, r.method, result);
    r.image = std::move(result.image);
    r.cameraRaysPerPixel = double(result.rays.camera) / pixels;
  }
  bench::interleave(
      measured, opt.reps,
      [&](Measured& r) {
        r.seconds.push_back(timedRender(scene, intersector, r.method, result));
        if (!bench::samePixels(result.image, r.image)) r.deterministic = false;
      },
      [&](int rep) { std::fprintf(stderr, "\rrepetition %d/%d", rep + 1, opt.reps); });
  std::fprintf(stderr, "\n");
  return measured;
}

// The CSV rows, also printed; false when some method was not deterministic.
bool writeRows(std::ofstream& csv, const std::vector<Measured>& measured,
               const rt::Framebuffer& reference) {
  csv << "method,parameter,spp_or_threshold,camera_rays_per_pixel,time_median_s,time_min_s,time_"
         "max_s,"
         "rmse_display,rmse_linear\n";
  std::printf("%-10s %-22s %8s %10s %10s %10s %10s %12s %12s\n", "method", "parameter", "value",
              "rays/px", "median s", "min s", "max s", "rmse disp", "rmse lin");
  bool allDeterministic = true;
  for (const Measured& r : measured) {
    const bench::ImageError e = bench::imageError(r.image, reference);
    const auto [med, lo, hi] = bench::summarize(r.seconds);
    char line[512];
    std::snprintf(line, sizeof line, "%s,%s,%g,%.4f,%.6f,%.6f,%.6f,%.6g,%.6g\n",
                  methodName(r.method).c_str(), parameterName(r.method).c_str(),
                  parameterValue(r.method), r.cameraRaysPerPixel, med, lo, hi, e.rmseDisplay,
                  e.rmseLinear);
    csv << line;
    std::printf("%-10s %-22s %8g %10.3f %10.4f %10.4f %10.4f %12.6f %12.6f%s\n",
                methodName(r.method).c_str(), parameterName(r.method).c_str(),
                parameterValue(r.method), r.cameraRaysPerPixel, med, lo, hi, e.rmseDisplay,
                e.rmseLinear, r.deterministic ? "" : "  (not deterministic)");
    allDeterministic = allDeterministic && r.deterministic;
  }
  return allDeterministic;
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parseOptions(argc, argv);
  try {
    // Open the output first, so that a bad path fails before minutes of rendering.
    std::ofstream csv = bench::openOutput(opt.out);

    std::vector<std::string> warnings;
    rt::Scene scene = rt::loadScene(opt.scene, warnings);
    for (const auto& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    scene.image.width = opt.width;
    scene.image.height = opt.height;
    // Geometry is fixed from here on; only scene.render changes between renders.
    const rt::EmbreeIntersector intersector(scene);
    const double pixels = double(opt.width) * double(opt.height);

    const Method refMethod{rt::Antialiasing::Stratified, opt.referenceSpp, 0.3f, 3};
    std::printf("aa_bench: %s at %dx%d, %d repetitions, reference stratified spp %d\n",
                opt.scene.c_str(), opt.width, opt.height, opt.reps, opt.referenceSpp);
    rt::RenderResult result;
    const double refSeconds = timedRender(scene, intersector, refMethod, result);
    const rt::Framebuffer reference = std::move(result.image);
    std::printf("reference: %.3f s, %.1f camera rays per pixel\n", refSeconds,
                double(result.rays.camera) / pixels);
    std::fflush(stdout);

    const std::vector<Measured> measured = measure(scene, intersector, opt);
    const bool allDeterministic = writeRows(csv, measured, reference);
    csv.close();
    if (!csv) throw std::runtime_error("error writing " + opt.out);
    writeMeta(opt, refSeconds);
    std::printf("wrote %s and %s\n", opt.out.c_str(), metaPath(opt.out).c_str());
    if (!allDeterministic) {
      std::fprintf(stderr, "aa_bench: some method gave different images on repeated runs\n");
      return 1;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "aa_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
