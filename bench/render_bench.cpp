// Whole-render throughput of the default scene, and the BVH build, on the Embree backend.
#include <benchmark/benchmark.h>

#include "embree_intersector.h"
#include "renderer.h"
#include "scene_loader.h"

namespace {

rt::Scene defaultScene(int width, int height) {
  std::vector<std::string> warnings;
  rt::Scene scene = rt::loadScene(RT_SOURCE_DIR "/scenes/whitted.json", warnings);
  scene.image.width = width;
  scene.image.height = height;
  return scene;
}

void BM_RenderWhitted(benchmark::State& state) {
  const rt::Scene scene = defaultScene(int(state.range(0)), int(state.range(0)) * 3 / 4);
  const rt::EmbreeIntersector intersector(scene);
  uint64_t rays = 0;
  for (auto _ : state) {
    const rt::RenderResult result = rt::render(scene, intersector);
    rays += result.rays.traced();
    benchmark::DoNotOptimize(result.image.pixels.data());
  }
  state.counters["rays/s"] = benchmark::Counter(double(rays), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderWhitted)->Arg(320)->Arg(640)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_BuildWhitted(benchmark::State& state) {
  const rt::Scene scene = defaultScene(64, 48);
  for (auto _ : state) {
    const rt::EmbreeIntersector intersector(scene);
    benchmark::DoNotOptimize(&intersector);
  }
}
BENCHMARK(BM_BuildWhitted)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
