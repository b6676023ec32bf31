// Study (c) of rt_accuracy_bench: render time against image error as max_depth and min_weight vary.
// Renders on Embree, errors against a naive double watertight reference.
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "accuracy.h"
#include "bench_images.h"
#include "embree_intersector.h"
#include "naive_intersector.h"
#include "renderer.h"
#include "scene_loader.h"

namespace accuracy {

namespace {

struct RenderCase {
  std::string sweep;  // "max_depth", "min_weight" or "default"
  int maxDepth;
  float minWeight;
  rt::Framebuffer image;
  uint64_t rays = 0;
  std::vector<double> seconds;
  bool deterministic = true;
};

// The reference: naive backend, double, watertight, max_depth 16, min_weight 0. Leaves the scene's
// render settings at those.
rt::Framebuffer referenceImage(rt::Scene& scene, double& seconds) {
  rt::NaiveOptions naiveOpt;
  naiveOpt.triangleTest = rt::TriangleTest::Watertight;
  naiveOpt.precision = rt::Precision::Double;
  const rt::NaiveIntersector naive(scene, naiveOpt);
  scene.render.maxDepth = 16;
  scene.render.minWeight = 0.0f;
  const auto t0 = Clock::now();
  rt::Framebuffer reference = rt::render(scene, naive).image;
  seconds = secondsSince(t0);
  return reference;
}

// Every case once untimed (which gives its image and ray count), then `reps` interleaved timed
// runs, each checked to give the same image.
void timeRenders(rt::Scene& scene, std::vector<RenderCase>& cases, int reps) {
  const rt::EmbreeIntersector embree(scene);
  const auto run = [&](RenderCase& c) {
    scene.render.maxDepth = c.maxDepth;
    scene.render.minWeight = c.minWeight;
    const auto s = Clock::now();
    rt::RenderResult r = rt::render(scene, embree);
    const double secs = secondsSince(s);
    return std::make_pair(std::move(r), secs);
  };
  for (RenderCase& c : cases) {  // untimed warm-up, which also gives the image
    auto [r, secs] = run(c);
    c.image = std::move(r.image);
    c.rays = r.rays.traced();
  }
  bench::interleave(cases, reps, [&](RenderCase& c) {
    auto [r, secs] = run(c);
    c.seconds.push_back(secs);
    if (!bench::samePixels(r.image, c.image)) c.deterministic = false;
  });
}

// One scene's rows; returns its entry of the meta file's "scenes".
std::string renderScene(const Options& opt, const std::string& rel, std::FILE* csv) {
  std::vector<std::string> warnings;
  rt::Scene scene = rt::loadScene(std::string(RT_SOURCE_DIR "/") + rel, warnings);
  for (const auto& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  scene.image.width = opt.width;
  scene.image.height = opt.height;
  const rt::Scene sceneDefaults = scene;
  double refSeconds = 0.0;
  const rt::Framebuffer reference = referenceImage(scene, refSeconds);

  std::vector<RenderCase> cases;
  for (int d : {0, 1, 2, 3, 4, 6, 8, 12, 16})
    cases.push_back({"max_depth", d, 0.0f, {}, 0, {}, true});
  for (float w : {1e-4f, 1e-3f, 1e-2f, 1e-1f})
    cases.push_back({"min_weight", 16, w, {}, 0, {}, true});
  cases.push_back(
      {"default", sceneDefaults.render.maxDepth, sceneDefaults.render.minWeight, {}, 0, {}, true});
  timeRenders(scene, cases, opt.reps);

  std::printf("render %s at %dx%d: reference (naive double) %.2f s\n", rel.c_str(), opt.width,
              opt.height, refSeconds);
  for (const RenderCase& c : cases) {
    const bench::ImageError e = bench::imageError(c.image, reference);
    const bench::Summary t = bench::summarize(c.seconds);
    std::fprintf(csv, "%s,%s,%d,%g,%llu,%.6f,%.6f,%.6f,%.6g,%.6g,%d\n", rel.c_str(),
                 c.sweep.c_str(), c.maxDepth, double(c.minWeight), (unsigned long long)c.rays,
                 t.median, t.min, t.max, e.rmseLinear, e.maxAbsLinear, c.deterministic ? 1 : 0);
    std::printf("  %-10s depth %2d min_weight %-6g rays %9llu  %.4f s  rmse %.3g  max %.3g%s\n",
                c.sweep.c_str(), c.maxDepth, double(c.minWeight), (unsigned long long)c.rays,
                t.median, e.rmseLinear, e.maxAbsLinear,
                c.deterministic ? "" : "  (not deterministic)");
  }
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "{\"scene\": \"%s\", \"reference_seconds\": %.3f, \"default_max_depth\": %d, "
                "\"default_min_weight\": %g}",
                rel.c_str(), refSeconds, sceneDefaults.render.maxDepth,
                double(sceneDefaults.render.minWeight));
  return buf;
}

}  // namespace

void renderStudy(const Options& opt, std::FILE* csv, std::string& metaOut) {
  const std::string scenes[] = {"scenes/whitted.json", "scenes/tests/mesh.json",
                                "scenes/shapes.json"};
  std::fprintf(
      csv,
      "scene,sweep,max_depth,min_weight,rays,time_median_s,time_min_s,time_max_s,rmse_linear,"
      "max_abs_linear,deterministic\n");
  std::string metaScenes;
  for (const std::string& rel : scenes)
    metaScenes += (metaScenes.empty() ? "" : ", ") + renderScene(opt, rel, csv);
  char meta[256];
  std::snprintf(meta, sizeof meta, "  \"render\": {\"width\": %d, \"height\": %d, \"scenes\": [",
                opt.width, opt.height);
  metaOut += meta + metaScenes + "]},\n";
}

}  // namespace accuracy
