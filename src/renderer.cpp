#include "renderer.h"

#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "camera.h"
#include "integrator.h"

namespace rt {

namespace {

constexpr int kTileSize = 16;
using Clock = std::chrono::steady_clock;

class ProgressBar {
 public:
  ProgressBar(bool enabled, size_t total) : enabled_(enabled), total_(total), start_(Clock::now()) {}

  void tileDone() {
    const size_t done = ++done_;
    if (!enabled_) return;
    std::unique_lock lock(mutex_, std::try_to_lock);  // whoever is printing, others go on
    if (!lock.owns_lock()) return;
    const int percent = int(100 * done / total_);
    if (percent == lastPercent_ && done != total_) return;
    lastPercent_ = percent;
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    const double eta = done > 0 ? elapsed * double(total_ - done) / double(done) : 0.0;
    constexpr int kWidth = 40;
    char bar[kWidth + 1];
    const int filled = percent * kWidth / 100;
    for (int i = 0; i < kWidth; ++i) bar[i] = i < filled ? '#' : '.';
    bar[kWidth] = '\0';
    std::fprintf(stderr, "\r[%s] %3d%%  ETA %5.1f s", bar, percent, eta);
    if (done == total_) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  bool enabled_;
  size_t total_;
  Clock::time_point start_;
  std::atomic<size_t> done_{0};
  std::mutex mutex_;
  int lastPercent_ = -1;
};

}  // namespace

RenderResult render(const Scene& scene, const Intersector& intersector, const RenderOptions& options) {
  const int width = scene.render.width, height = scene.render.height;
  RenderResult result;
  result.image = Framebuffer(width, height);
  const PinholeCamera camera(scene.camera, width, height);
  const WhittedIntegrator integrator(scene, intersector);
  const int tilesX = (width + kTileSize - 1) / kTileSize;
  const int tilesY = (height + kTileSize - 1) / kTileSize;
  const size_t tileCount = size_t(tilesX) * size_t(tilesY);
  ProgressBar progress(options.progress, tileCount);
  std::mutex countersMutex;

  const auto start = Clock::now();
  tbb::parallel_for(tbb::blocked_range<size_t>(0, tileCount), [&](const tbb::blocked_range<size_t>& range) {
    // Embree wants flush-to-zero and denormals-are-zero on every thread that traces.
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    RayCounters counters;
    std::array<Ray, kTileSize * kTileSize> rays;
    std::array<Hit, kTileSize * kTileSize> hits;
    for (size_t tile = range.begin(); tile != range.end(); ++tile) {
      const int x0 = int(tile % size_t(tilesX)) * kTileSize, y0 = int(tile / size_t(tilesX)) * kTileSize;
      const int x1 = std::min(x0 + kTileSize, width), y1 = std::min(y0 + kTileSize, height);
      // The tile's camera rays as one batch, so packets can trace them without touching shading.
      size_t n = 0;
      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) rays[n++] = camera.ray(x + 0.5, y + 0.5);
      intersector.intersectCoherent(std::span(rays.data(), n), std::span(hits.data(), n));
      n = 0;
      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x, ++n) result.image.at(x, y) = integrator.shadeCameraRay(rays[n], hits[n], counters);
      progress.tileDone();
    }
    std::lock_guard lock(countersMutex);
    result.rays += counters;
  });
  result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

}  // namespace rt
