// rt_shape_loop_bench: few analytic shapes as Embree user geometry against a loop beside the BVH.
//
//   rt_shape_loop_bench [--out FILE.csv] [--reps N] [--size WxH]
//
// For N spheres (N = 1 … 64, and whitted.json's own scene) a whole render with
// EmbreeOptions::analyticLoopUpTo = 0 (every sphere in Embree's BVH, one user-geometry callback
// per candidate) and with it above N (every sphere tested by every ray, beside the BVH, as the
// planes are). The scenes: N spheres of radius 0.5 on a square grid of spacing 1.5 in the view,
// a floor plane, two point lights; one sphere in three a mirror, one in five glass, so that
// reflection, refraction and shadow rays all meet them. Each render at 1 and 2 threads
// (tbb::global_control); repetitions interleaved (bench_stats.h), the first discarded. One CSV row
// per timed render: scene, spheres, mode, threads, rep, seconds, rays. bench/plot_shape_loop.py
// writes the table, the bootstrap intervals and the chart.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <tbb/global_control.h>

#include "bench_cli.h"
#include "bench_stats.h"
#include "embree_intersector.h"
#include "renderer.h"
#include "scene_loader.h"

namespace {

std::string spheresScene(int n, int width, int height) {
  const int side = int(std::ceil(std::sqrt(double(n))));
  const double extent = 1.5 * (side - 1);
  std::string objects =
      R"({ "type": "plane", "point": [0, -0.5, 0], "normal": [0, 1, 0], "material": "floor" })";
  for (int i = 0; i < n; ++i) {
    const double x = 1.5 * (i % side) - extent / 2, z = -1.5 * (i / side);
    const char* material = i % 5 == 4 ? "glass" : i % 3 == 2 ? "mirror" : "plastic";
    objects += ",\n{ \"type\": \"sphere\", \"center\": [" + std::to_string(x) + ", 0, " +
               std::to_string(z) + "], \"radius\": 0.5, \"material\": \"" + material + "\" }";
  }
  const double back = 1.5 * (side - 1);
  return R"({ "image": { "width": )" + std::to_string(width) + R"(, "height": )" +
         std::to_string(height) + R"( },
  "camera": { "from": [0, )" +
         std::to_string(1.0 + 0.5 * extent) + ", " + std::to_string(2.5 + 1.2 * extent) +
         R"(], "to": [0, 0, )" + std::to_string(-back / 2) +
         R"(], "fov_y": 50 },
  "materials": {
    "floor": { "diffuse": [0.7, 0.7, 0.7], "checker": { "color": [0.2, 0.2, 0.2], "size": 1 } },
    "plastic": { "diffuse": [0.2, 0.4, 0.8], "specular": [0.5, 0.5, 0.5], "shininess": 40 },
    "mirror": { "diffuse": [0.05, 0.05, 0.05], "reflect": [0.8, 0.8, 0.8] },
    "glass": { "diffuse": [0, 0, 0], "reflect": [0.06, 0.06, 0.06], "transmit": [0.9, 0.9, 0.9],
               "ior": 1.5 } },
  "lights": [ { "type": "point", "position": [4, 7, 6], "intensity": 0.8 },
              { "type": "point", "position": [-5, 4, 3], "intensity": 0.6 } ],
  "objects": [ )" +
         objects + " ] }";
}

struct Config {
  std::string scene;
  int spheres;
  bool loop;
  int threads;
  const rt::Scene* data;
};

}  // namespace

int main(int argc, char** argv) {
  std::string out = "bench/results/shape_loop.csv";
  int reps = 10, width = 320, height = 240;
  bench::CommandLine cli("rt_shape_loop_bench",
                         "Few analytic shapes in Embree's BVH against a loop beside it.");
  cli.text("--out", out, "The CSV to write", "FILE.csv");
  cli.integer("--reps", reps, 1, 100000, "--reps wants a positive integer",
              "Timed repetitions (one more is discarded)");
  cli.size("--size", width, height, 1, 8192, 1, "--size wants WxH, e.g. 320x240", "Image size");
  cli.parse(argc, argv);

  std::vector<rt::Scene> scenes;
  std::vector<std::pair<std::string, int>> names;
  const int counts[] = {1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 64};
  std::vector<std::string> warnings;
  scenes.reserve(std::size(counts) + 1);
  for (const int n : counts) {
    scenes.push_back(rt::loadSceneText(spheresScene(n, width, height), "spheres", ".", warnings));
    names.push_back({"spheres", n});
  }
  scenes.push_back(rt::loadScene(std::string(RT_SOURCE_DIR) + "/scenes/whitted.json", warnings));
  names.push_back({"whitted.json", int(scenes.back().spheres.size())});
  std::vector<Config> configs;
  for (size_t s = 0; s < scenes.size(); ++s)
    for (const bool loop : {false, true})
      for (const int threads : {1, 2})
        configs.push_back({names[s].first, names[s].second, loop, threads, &scenes[s]});

  std::ofstream csv(out);
  csv << "scene,spheres,mode,threads,rep,seconds,rays\n";
  int rep = -1;
  bench::interleave(
      configs, reps + 1,
      [&](const Config& c) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(c.threads));
        rt::EmbreeOptions options;
        options.threads = c.threads;
        options.analyticLoopUpTo = c.loop ? size_t(-1) : 0;
        const rt::EmbreeIntersector intersector(*c.data, options);
        const rt::RenderResult r = rt::render(*c.data, intersector);
        if (rep < 0) return;
        csv << c.scene << ',' << c.spheres << ',' << (c.loop ? "loop" : "bvh") << ',' << c.threads
            << ',' << rep << ',' << r.seconds << ',' << r.rays.traced() << '\n';
      },
      [&](int) { ++rep; });
  std::printf("rt_shape_loop_bench: %s\n", out.c_str());
  return 0;
}
