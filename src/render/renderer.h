// Renders a scene in tiles on oneTBB: the same framebuffer on any number of threads.
#pragma once

#include <optional>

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

// tiles start at multiples of 16 (clipped to the image and the crop)
inline constexpr int kTileSize = 16;

// The order in which the camera rays of `tile`'s pixels go to the intersector: 4×4 pixel blocks,
// blocks row by row and pixels row by row within each, so 16 consecutive rays are one square of
// neighbours (clipped at the tile's edge). Writes at most 256 positions; returns how many.
size_t cameraRayOrder(const PixelWindow& tile, PixelPosition* out);

struct RenderOptions {
  bool progress = false;  // a progress bar with percentage and ETA on stderr
  AovSelection aovs;      // first-hit channels to gather
  // render only these pixels, the rest black; same values as a full render
  std::optional<PixelWindow> crop;
  CameraShading shading = CameraShading::Whitted;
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
