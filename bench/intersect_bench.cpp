// The C++ side of the Python binding's overhead (bench/python_bench.py): the rays of a file traced
// through a scene's intersector in one call of intersectBatch, the loop rt.Intersector.intersect
// runs, on one thread. Prints one JSON line: the seconds of each repeat and their median.
//
//   rt_intersect_bench --scene S --rays R.f32 [--repeats 5] [--coherent] [--backend naive]
//
// R.f32 holds N rays as float32 origin x, y, z then direction x, y, z.
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "gltf_loader.h"
#include "make_intersector.h"
#include "ray_batch.h"
#include "scene_loader.h"

int main(int argc, char** argv) {
  CLI::App app(
      "rt_intersect_bench: ray batches through intersectBatch, as rt.Intersector runs them");
  std::string scenePath, raysPath, backend = "embree";
  int repeats = 5;
  bool coherent = false;
  app.add_option("--scene", scenePath, "The scene")->required();
  app.add_option("--rays", raysPath, "float32 rays, 6 per ray")->required();
  app.add_option("--repeats", repeats, "Timed calls")->check(CLI::Range(1, 1000));
  app.add_flag("--coherent", coherent, "Batches of 16 through intersectCoherent");
  app.add_option("--backend", backend, "embree or naive")
      ->check(CLI::IsMember({"embree", "naive"}));
  CLI11_PARSE(app, argc, argv);

  std::vector<std::string> warnings;
  const rt::Scene scene = rt::isGltfPath(scenePath) ? rt::loadGltf(scenePath, warnings)
                                                    : rt::loadScene(scenePath, warnings);
  std::ifstream in(raysPath, std::ios::binary | std::ios::ate);
  const size_t bytes = size_t(in.tellg());
  if (!in || bytes % (6 * sizeof(float)) != 0) {
    std::fprintf(stderr, "%s: not a whole number of 6-float rays\n", raysPath.c_str());
    return 2;
  }
  std::vector<float> raw(bytes / sizeof(float));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(raw.data()), std::streamsize(bytes));
  const size_t n = raw.size() / 6;
  std::vector<rt::Ray> rays(n);
  for (size_t i = 0; i < n; ++i)
    rays[i] = rt::Ray{{raw[6 * i], raw[6 * i + 1], raw[6 * i + 2]},
                      {raw[6 * i + 3], raw[6 * i + 4], raw[6 * i + 5]}};

  rt::BackendOptions options;
  options.backend = backend == "naive" ? rt::Backend::Naive : rt::Backend::Embree;
  options.embree.threads = 1;
  const auto intersector = rt::makeIntersector(scene, options);
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
  std::vector<double> seconds;
  size_t hits = 0;
  for (int r = 0; r < repeats; ++r) {
    // One call as a caller makes it: its answers in arrays of its own, allocated with it.
    const auto start = std::chrono::steady_clock::now();
    std::unique_ptr<float[]> t(new float[n]), uv(new float[2 * n]), normal(new float[3 * n]);
    std::unique_ptr<uint32_t[]> geometry(new uint32_t[n]), primitive(new uint32_t[n]);
    const rt::BatchHits out{t.get(), geometry.get(), primitive.get(), uv.get(), normal.get()};
    rt::intersectBatch(scene, *intersector, rays, 0, nullptr, out, coherent);
    seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    if (r == 0)
      for (size_t i = 0; i < n; ++i) hits += t[i] < 1e30f;
  }
  std::vector<double> sorted = seconds;
  std::sort(sorted.begin(), sorted.end());
  std::printf("{\"rays\": %zu, \"hits\": %zu, \"median\": %.6f, \"seconds\": [", n, hits,
              sorted[sorted.size() / 2]);
  for (size_t i = 0; i < seconds.size(); ++i) std::printf("%s%.6f", i ? ", " : "", seconds[i]);
  std::printf("]}\n");
  return 0;
}
