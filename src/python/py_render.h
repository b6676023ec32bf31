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

// The result's image and AOV arrays (py_arrays.cpp).
void addResultArrays(nb::class_<PyRenderResult>& result);

// Runs `work` with the GIL released. On Python's main thread it runs on a thread of its own while
// the main thread checks for Ctrl-C every 20 ms: on SIGINT it sets `cancel` (when given), waits
// for `work` to return and raises KeyboardInterrupt. Elsewhere (where Python runs no signal
// handler) it runs in place. Rethrows what `work` throws.
void runInterruptibly(const std::function<void()>& work, std::atomic<bool>* cancel);

}  // namespace rt::py
