// Renders a scene in tiles on oneTBB: the same framebuffer on any number of threads.
#pragma once

#include <atomic>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "aov.h"
#include "camera_shader.h"
#include "framebuffer.h"
#include "intersector.h"
#include "ray_counters.h"
#include "scene.h"

namespace rt {

// Pixels [x0, x1) × [y0, y1).
struct PixelWindow {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

// A pixel position.
struct PixelPosition {
  int x, y;
};

// Why `crop` does not fit a width × height image ("the window x0,y0,x1,y1 must satisfy ..."), or
// nullopt when it does: 0 <= x0 < x1 <= width and 0 <= y0 < y1 <= height.
std::optional<std::string> cropProblem(const PixelWindow& crop, int width, int height);

// tiles start at multiples of 16 (clipped to the image and the crop)
inline constexpr int kTileSize = 16;

// The order in which the camera rays of `tile`'s pixels go to the intersector: 4×4 pixel blocks,
// blocks row by row and pixels row by row within each, so 16 consecutive rays are one square of
// neighbours (clipped at the tile's edge). Writes at most 256 positions; returns how many.
size_t cameraRayOrder(const PixelWindow& tile, PixelPosition* out);

struct RenderResult;

// The image's tiles, in the renderer's order: row by row, kTileSize apart.
inline size_t tileCount(int width, int height) {
  return size_t((width + kTileSize - 1) / kTileSize) * size_t((height + kTileSize - 1) / kTileSize);
}

// Tile `index`'s pixels: clipped to the image and to `window` (the crop, or the whole image);
// empty (x0 >= x1 or y0 >= y1) when the tile lies outside the window.
PixelWindow tileWindow(size_t index, int width, int height, const PixelWindow& window);

// Which tiles a render traces: by default all of them, at once. A distributed render
// (app/distributed_render.h) traces, one batch at a time, the tiles its coordinator hands out,
// and gathers the others' pixels into the result between batches. Every pixel depends only on
// its position, so the image is the same however the tiles are shared out.
class TileFeed {
 public:
  virtual ~TileFeed() = default;
  // The next tiles to trace (indices in the renderer's order) into `result`, whose buffers are
  // sized; empty when this process has no more. Called between batches, never concurrently.
  virtual std::vector<size_t> next(RenderResult& result) = 0;
  // The tiles of the last next() are traced: their pixels are in `result`.
  virtual void traced(const std::vector<size_t>& tiles, RenderResult& result) = 0;
};

struct RenderOptions {
  bool progress = false;  // a progress bar with percentage and ETA on stderr
  AovSelection aovs;      // first-hit channels to gather
  // render only these pixels, the rest black; same values as a full render
  std::optional<PixelWindow> crop;
  CameraShading shading = CameraShading::Whitted;
  TileFeed* feed = nullptr;  // none: every tile, all at once
  // When set and it turns true, tiles not yet started are skipped: the render returns within
  // about one tile's time per thread, its image incomplete (the caller discards it).
  const std::atomic<bool>* cancel = nullptr;
};

struct RenderResult {
  Framebuffer image;
  AovBuffers aovs;  // sized only when options.aovs.any()
  RayCounters rays;
  double seconds = 0.0;
  // when the first tile finished: seconds since the process started
  double firstTileSinceStart = -1.0;
  double firstTileUnix = 0.0;  // and on the wall clock (process_clock.h)
};

RenderResult render(const Scene& scene, const Intersector& intersector,
                    const RenderOptions& options = {});

}  // namespace rt
