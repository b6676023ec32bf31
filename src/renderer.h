// Renders a scene in tiles on oneTBB: the same framebuffer on any number of threads.
#pragma once

#include "framebuffer.h"
#include "intersector.h"
#include "ray_counters.h"
#include "scene.h"

namespace rt {

struct RenderOptions {
  bool progress = false;  // a progress bar with percentage and ETA on stderr
};

struct RenderResult {
  Framebuffer image;
  RayCounters rays;
  double seconds = 0.0;
};

RenderResult render(const Scene& scene, const Intersector& intersector, const RenderOptions& options = {});

}  // namespace rt
