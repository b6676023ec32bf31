// rt_accuracy_bench: accuracy against cost of rt's ray–primitive tests and of its renders.
//
// Three studies measured in one run:
//  (a) ray/triangle tests: every method of triangle_tests.h in float and double, and Embree's
//      triangles (default and RTC_SCENE_FLAG_ROBUST): ns per ray, leaks at shared edges and
//      shared vertices, double hits, and the hit-distance error on ordinary interior hits;
//  (b) ray/sphere and ray/cylinder roots in float (stable, and the textbook form when built with
//      quadratic_form.h): ns per test and the near root's relative error as distance/radius grows;
//  (c) whole renders on Embree: time against image error versus a naive double watertight
//      reference as max_depth and min_weight vary.
//
//   rt_accuracy_bench [--out-dir DIR] [--reps N] [--size WxH] [--rays-scale F]
//
// Writes DIR/accuracy_triangles.csv, accuracy_triangle_leaks.csv, accuracy_quadratics.csv,
// accuracy_render.csv and accuracy.meta.json; bench/plot_accuracy.py draws them.
//
// The files: accuracy_geometry.cpp builds the triangle configurations of (a) (its comment gives
// their geometry) and accuracy_triangles.cpp runs the tests on them; accuracy_quadratics.cpp is
// (b), accuracy_render.cpp (c).
//
// Times are single-threaded, of tight loops over the same rays; methods are interleaved within
// each repetition, the starting method rotating; median, minimum and maximum over repetitions.
// Renders are timed on all threads, like aa_bench.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>

#include "accuracy.h"
#include "bench_cli.h"
#include "bench_report.h"

namespace {

using accuracy::Options;
using bench::secondsSince;

Options parseOptions(int argc, char** argv) {
  Options o;
  bench::CommandLine cli(
      "rt_accuracy_bench",
      "Accuracy against cost: triangle tests and Embree, sphere and cylinder roots, and whole "
      "renders as max_depth and min_weight vary.");
  cli.text("--out-dir", o.outDir, "Where the CSVs and accuracy.meta.json go", "DIR");
  cli.integer("--reps", o.reps, 1, 1000, "--reps wants a positive integer", "Timed repetitions");
  cli.size("--size", o.width, o.height, 1, 4096, 1, "--size wants WxH, e.g. 160x120",
           "Render size of study (c)");
  cli.checked("--rays-scale", "Scales the rays of studies (a) and (b)", "F",
              bench::defaultText(o.raysScale), "--rays-scale wants a number in (0, 16]",
              [&o](const std::string& v) {
                const auto x = bench::numberIn(v, 0.0, 16.0);
                if (!x || !(*x > 0.0)) return false;
                o.raysScale = *x;
                return true;
              });
  cli.parse(argc, argv);
  return o;
}

std::FILE* openCsv(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error("cannot write " + path);
  return f;
}

void closeCsv(std::FILE* f, const std::string& path) {
  if (std::ferror(f) || std::fclose(f) != 0) throw std::runtime_error("error writing " + path);
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parseOptions(argc, argv);
  try {
    const auto start = bench::Clock::now();
    std::filesystem::create_directories(opt.outDir);
    const std::string triPath = opt.outDir + "/accuracy_triangles.csv";
    const std::string leakPath = opt.outDir + "/accuracy_triangle_leaks.csv";
    const std::string quadPath = opt.outDir + "/accuracy_quadratics.csv";
    const std::string renderPath = opt.outDir + "/accuracy_render.csv";
    std::FILE* triCsv = openCsv(triPath);
    std::FILE* leakCsv = openCsv(leakPath);
    std::FILE* quadCsv = openCsv(quadPath);
    std::FILE* renderCsv = openCsv(renderPath);
    std::string meta = "{\n";
    char head[256];
    std::snprintf(head, sizeof head,
                  "  \"repetitions\": %d,\n  \"hardware_threads\": %u,\n  \"rays_scale\": %g,\n",
                  opt.reps, std::thread::hardware_concurrency(), opt.raysScale);
    meta += head;

    accuracy::triangleStudy(opt, triCsv, leakCsv, meta);
    closeCsv(triCsv, triPath);
    closeCsv(leakCsv, leakPath);
    accuracy::quadraticStudy(opt, quadCsv, meta);
    closeCsv(quadCsv, quadPath);
    accuracy::renderStudy(opt, renderCsv, meta);
    closeCsv(renderCsv, renderPath);

    char tail[128];
    std::snprintf(tail, sizeof tail, "  \"total_seconds\": %.1f\n}\n", secondsSince(start));
    meta += tail;
    const std::string metaPath = opt.outDir + "/accuracy.meta.json";
    std::ofstream m(metaPath);
    m << meta;
    m.close();
    if (!m) throw std::runtime_error("cannot write " + metaPath);
    std::printf("wrote %s, %s, %s, %s and %s in %.0f s\n", triPath.c_str(), leakPath.c_str(),
                quadPath.c_str(), renderPath.c_str(), metaPath.c_str(), secondsSince(start));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rt_accuracy_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}