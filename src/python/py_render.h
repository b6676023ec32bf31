// A render's result as the module keeps it: the framebuffer and AOVs numpy views look into, and
// its figures.
#pragma once

#include <atomic>
#include <functional>
#include <vector>

#include "intersector.h"
#include "py_common.h"
#include "renderer.h"

namespace rt::py {

struct PyRenderResult {
  RenderResult result;
  IntersectorStats backend;
  double buildSeconds = 0;
  int threads = 0;
  std::vector<FileIdentity> inputFiles;  // the scene's files, which rt.save will not replace
  nb::dict stats;
};

// Runs `work` on a thread of its own with the GIL released, checking for Ctrl-C every 20 ms: on
// SIGINT sets `cancel` (when given), waits for `work` to return and raises KeyboardInterrupt.
// Rethrows what `work` throws.
// The result's image and AOV arrays (py_arrays.cpp).
void addResultArrays(nb::class_<PyRenderResult>& result);

void runInterruptibly(const std::function<void()>& work, const std::atomic<bool>* cancel);

}  // namespace rt::py
