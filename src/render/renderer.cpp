#include "renderer.h"

#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "aov_shader.h"
#include "camera.h"
#include "eye_light.h"
#include "image_output.h"
#include "integrator.h"
#include "process_clock.h"
#include "sample_hash.h"

namespace rt {

namespace {

constexpr size_t kTilePixels = size_t(kTileSize) * kTileSize;
constexpr int kBlockSize = 4;  // camera rays go to the intersector 4×4 pixels at a time: one packet
using Clock = std::chrono::steady_clock;

class ProgressBar {
 public:
  ProgressBar(bool enabled, size_t total)
      : enabled_(enabled), total_(total), start_(Clock::now()) {}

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
    std::fflush(stderr);
  }

  // The last tile's update may have been skipped while another thread printed.
  void finish() {
    if (!enabled_) return;
    std::fprintf(stderr, "\r[%s] 100%%  ETA   0.0 s\n", std::string(40, '#').c_str());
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

struct Tile {
  int x0, y0, x1, y1;
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
};

// Per-task scratch, allocated once per task, reused by every tile it renders.
struct Scratch {
  std::array<PixelPosition, kTilePixels> pixels;
  std::array<glm::dvec2, kTilePixels> positions;  // image positions of the pixels' samples
  std::array<Ray, kTilePixels> rays;
  std::array<Hit, kTilePixels> hits;
  std::vector<Color> lattice;  // adaptive: the tile's pixel corners
  std::vector<Color> fine;     // adaptive: one pixel's subdivided corners
  std::vector<uint8_t> known;
};

class TileRenderer {
 public:
  TileRenderer(const Scene& scene, const Intersector& intersector, const CameraShader& shader,
               Framebuffer& image)
      : settings_(scene.image),
        intersector_(intersector),
        camera_(scene.camera, settings_.width, settings_.height),
        shader_(shader),
        aovShader_(scene),
        image_(image) {}

  void render(const Tile& tile, Scratch& scratch, RayCounters& counters) const {
    if (settings_.aa == Antialiasing::Adaptive)
      renderAdaptive(tile, scratch, counters);
    else
      renderStratified(tile, scratch, counters);
  }

  // First-hit channels from one ray through each pixel's centre, never averaged over samples.
  // Not counted as camera rays: the stats describe the image's rays.
  void gatherAovs(const Tile& tile, Scratch& scratch, AovBuffers& aovs) const {
    size_t n = 0;
    for (int y = tile.y0; y < tile.y1; ++y)
      for (int x = tile.x0; x < tile.x1; ++x) scratch.rays[n++] = camera_.ray(x + 0.5, y + 0.5);
    intersector_.intersectCoherent(std::span(scratch.rays.data(), n),
                                   std::span(scratch.hits.data(), n));
    n = 0;
    for (int y = tile.y0; y < tile.y1; ++y)
      for (int x = tile.x0; x < tile.x1; ++x, ++n)
        aovs.at(x, y) = aovShader_.shade(scratch.rays[n], scratch.hits[n]);
  }

 private:
  // Traces a batch of camera rays (a tile's worth at most) and returns their radiance in place.
  void traceBatch(size_t n, Scratch& scratch, Color* out, RayCounters& counters) const {
    intersector_.intersectCoherent(std::span(scratch.rays.data(), n),
                                   std::span(scratch.hits.data(), n));
    shader_.shadeCameraRays(std::span(scratch.rays.data(), n), std::span(scratch.hits.data(), n),
                            std::span(out, n), counters);
  }

  // N jittered samples per pixel on a g × g grid, g = ⌈√N⌉, box-filtered; N = 1 is the pixel
  // centre. Strata go in a Latin order (sample s in column s mod g, row (⌊s/g⌋ + s) mod g), so
  // every g consecutive samples cover each row and each column once, and N < g² does not leave
  // part of the pixel unsampled. The tile's camera rays go as one batch per sample index.
  void renderStratified(const Tile& tile, Scratch& scratch, RayCounters& counters) const {
    const int spp = settings_.spp;
    const int grid = int(std::ceil(std::sqrt(double(spp))));
    std::array<Color, kTilePixels> sum;
    std::array<Color, kTilePixels> radiance;
    sum.fill(Color(0.0f));
    const size_t count =
        cameraRayOrder(PixelWindow{tile.x0, tile.y0, tile.x1, tile.y1}, scratch.pixels.data());
    for (int s = 0; s < spp; ++s) {
      for (size_t n = 0; n < count; ++n) {
        const int x = scratch.pixels[n].x, y = scratch.pixels[n].y;
        glm::dvec2& at = scratch.positions[n];
        at = glm::dvec2(x + 0.5, y + 0.5);
        if (spp > 1) {
          const SampleJitter j = sampleJitter(uint32_t(x), uint32_t(y), uint32_t(s));
          const int column = s % grid, row = (s / grid + column) % grid;
          at = glm::dvec2(x + (double(column) + j.dx) / grid, y + (double(row) + j.dy) / grid);
        }
      }
      camera_.rays(scratch.positions.data(), count, scratch.rays.data());
      traceBatch(count, scratch, radiance.data(), counters);
      for (size_t i = 0; i < count; ++i) sum[i] += radiance[i];
    }
    const float scale = 1.0f / float(spp);
    for (size_t i = 0; i < count; ++i)
      image_.at(scratch.pixels[i].x, scratch.pixels[i].y) = spp == 1 ? sum[i] : sum[i] * scale;
  }

  static float displayDifference(const Color& a, const Color& b) {
    float d = 0.0f;
    for (int c = 0; c < 3; ++c) d += std::abs(displayValue(a[c]) - displayValue(b[c]));
    return d;
  }

  static float displayValue(float linear) { return float(encodeSrgb8(linear)) / 255.0f; }

  // Whitted's adaptive supersampling (POV-Ray's method 2): samples at pixel corners on one global
  // lattice; a square whose corners differ by more than the threshold is split in four, down to
  // aa_depth, sharing corner samples; each square's value is the mean of its children's.
  void renderAdaptive(const Tile& tile, Scratch& scratch, RayCounters& counters) const {
    const int lw = tile.width() + 1, lh = tile.height() + 1;
    scratch.lattice.resize(size_t(lw) * size_t(lh));
    // The corner lattice in batches of at most a tile's worth of rays.
    size_t n = 0, first = 0;
    for (int j = 0; j < lh; ++j)
      for (int i = 0; i < lw; ++i) {
        scratch.rays[n++] = camera_.ray(tile.x0 + i, tile.y0 + j);
        if (n == kTilePixels) {
          traceBatch(n, scratch, scratch.lattice.data() + first, counters);
          first += n;
          n = 0;
        }
      }
    if (n > 0) traceBatch(n, scratch, scratch.lattice.data() + first, counters);

    const int side = (1 << settings_.aaDepth) + 1;
    scratch.fine.resize(size_t(side) * size_t(side));
    scratch.known.resize(size_t(side) * size_t(side));
    for (int y = tile.y0; y < tile.y1; ++y)
      for (int x = tile.x0; x < tile.x1; ++x) {
        const auto corner = [&](int i, int j) -> const Color& {
          return scratch.lattice[size_t(y - tile.y0 + j) * size_t(lw) + size_t(x - tile.x0 + i)];
        };
        std::fill(scratch.known.begin(), scratch.known.end(), uint8_t(0));
        const int last = side - 1;
        const auto seed = [&](int i, int j, const Color& c) {
          scratch.fine[size_t(j) * size_t(side) + size_t(i)] = c;
          scratch.known[size_t(j) * size_t(side) + size_t(i)] = 1;
        };
        seed(0, 0, corner(0, 0));
        seed(last, 0, corner(1, 0));
        seed(0, last, corner(0, 1));
        seed(last, last, corner(1, 1));
        image_.at(x, y) = subdivide(x, y, 0, 0, last, 0, scratch, counters);
      }
  }

  // The mean over the square with corner (i, j) and side `size` in units of the finest lattice.
  Color subdivide(int x, int y, int i, int j, int size, int depth, Scratch& scratch,
                  RayCounters& counters) const {
    const int side = (1 << settings_.aaDepth) + 1;
    const double step = 1.0 / double(side - 1);
    const auto sample = [&](int si, int sj) -> Color {
      const size_t k = size_t(sj) * size_t(side) + size_t(si);
      if (!scratch.known[k]) {
        const Ray ray = camera_.ray(x + si * step, y + sj * step);
        Hit hit;
        intersector_.intersect(ray, hit);
        scratch.fine[k] = shader_.shadeCameraRay(ray, hit, counters);
        scratch.known[k] = 1;
      }
      return scratch.fine[k];
    };
    const Color c00 = sample(i, j), c10 = sample(i + size, j), c01 = sample(i, j + size),
                c11 = sample(i + size, j + size);
    const float t = settings_.aaThreshold;
    const bool split = depth < settings_.aaDepth &&
                       (displayDifference(c00, c10) > t || displayDifference(c00, c01) > t ||
                        displayDifference(c00, c11) > t || displayDifference(c10, c01) > t ||
                        displayDifference(c10, c11) > t || displayDifference(c01, c11) > t);
    if (!split) return 0.25f * (c00 + c10 + c01 + c11);
    const int half = size / 2;
    return 0.25f * (subdivide(x, y, i, j, half, depth + 1, scratch, counters) +
                    subdivide(x, y, i + half, j, half, depth + 1, scratch, counters) +
                    subdivide(x, y, i, j + half, half, depth + 1, scratch, counters) +
                    subdivide(x, y, i + half, j + half, half, depth + 1, scratch, counters));
  }

  const ImageSettings& settings_;
  const Intersector& intersector_;
  const PinholeCamera camera_;
  const CameraShader& shader_;
  const AovShader aovShader_;
  Framebuffer& image_;
};

}  // namespace

std::optional<std::string> cropProblem(const PixelWindow& c, int width, int height) {
  if (0 <= c.x0 && c.x0 < c.x1 && c.x1 <= width && 0 <= c.y0 && c.y0 < c.y1 && c.y1 <= height)
    return std::nullopt;
  return "the window " + std::to_string(c.x0) + "," + std::to_string(c.y0) + "," +
         std::to_string(c.x1) + "," + std::to_string(c.y1) +
         " must satisfy 0 <= x0 < x1 <= " + std::to_string(width) +
         " and 0 <= y0 < y1 <= " + std::to_string(height);
}

size_t cameraRayOrder(const PixelWindow& tile, PixelPosition* out) {
  size_t n = 0;
  for (int by = tile.y0; by < tile.y1; by += kBlockSize)
    for (int bx = tile.x0; bx < tile.x1; bx += kBlockSize)
      for (int y = by; y < std::min(by + kBlockSize, tile.y1); ++y)
        for (int x = bx; x < std::min(bx + kBlockSize, tile.x1); ++x) out[n++] = {x, y};
  return n;
}

PixelWindow tileWindow(size_t index, int width, int height, const PixelWindow& window) {
  const int tilesX = (width + kTileSize - 1) / kTileSize;
  const int x0 = int(index % size_t(tilesX)) * kTileSize,
            y0 = int(index / size_t(tilesX)) * kTileSize;
  // Clipped to the crop window: every sample depends only on its global position.
  return {std::max(x0, window.x0), std::max(y0, window.y0),
          std::min({x0 + kTileSize, width, window.x1}),
          std::min({y0 + kTileSize, height, window.y1})};
}

RenderResult render(const Scene& scene, const Intersector& intersector,
                    const RenderOptions& options) {
  const int width = scene.image.width, height = scene.image.height;
  RenderResult result;
  result.image = Framebuffer(width, height);
  const WhittedIntegrator whitted(scene, intersector);
  const EyeLightShader eyeLight(scene);
  const CameraShader& shader = options.shading == CameraShading::EyeLight
                                   ? static_cast<const CameraShader&>(eyeLight)
                                   : whitted;
  const TileRenderer tileRenderer(scene, intersector, shader, result.image);
  if (options.aovs.any()) {
    result.aovs.selection = options.aovs;
    result.aovs.width = width;
    result.aovs.height = height;
    result.aovs.pixels.assign(size_t(width) * size_t(height), PixelAov{});
  }
  const PixelWindow window = options.crop.value_or(PixelWindow{0, 0, width, height});
  const size_t allTiles = tileCount(width, height);
  ProgressBar progress(options.progress, allTiles);
  std::mutex countersMutex;
  std::once_flag firstTile;
  // Traces tiles[0, n) (all tiles when `tiles` is null).
  const auto trace = [&](const size_t* tiles, size_t n) {
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, n), [&](const tbb::blocked_range<size_t>& range) {
          // Embree wants flush-to-zero and denormals-are-zero on every thread that traces.
          _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
          _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
          RayCounters counters;
          // Default-initialised, not zeroed first: each tile writes what it reads.
          std::unique_ptr<Scratch> scratch(new Scratch);
          for (size_t i = range.begin(); i != range.end(); ++i) {
            if (options.cancel && options.cancel->load(std::memory_order_relaxed)) break;
            const PixelWindow w = tileWindow(tiles ? tiles[i] : i, width, height, window);
            const Tile tile{w.x0, w.y0, w.x1, w.y1};
            if (tile.x0 < tile.x1 && tile.y0 < tile.y1) {
              tileRenderer.render(tile, *scratch, counters);
              if (options.aovs.any()) tileRenderer.gatherAovs(tile, *scratch, result.aovs);
              std::call_once(firstTile, [&] {
                result.firstTileSinceStart = secondsSinceProcessStart();
                result.firstTileUnix = unixSeconds();
              });
            }
            progress.tileDone();
          }
          std::lock_guard lock(countersMutex);
          result.rays += counters;
        });
  };

  const auto start = Clock::now();
  if (!options.feed) {
    trace(nullptr, allTiles);
  } else {
    for (std::vector<size_t> batch = options.feed->next(result); !batch.empty();
         batch = options.feed->next(result)) {
      trace(batch.data(), batch.size());
      options.feed->traced(batch, result);
    }
  }
  result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  progress.finish();
  return result;
}

}  // namespace rt
