// `rt render`: what the command line asked for, and running it.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "embree_intersector.h"
#include "integrator.h"
#include "model_files.h"
#include "naive_intersector.h"
#include "quadratic_form.h"
#include "scene.h"

namespace rt {

struct RenderCommand {
  std::string scene;
  std::vector<std::string> outputs;
  std::optional<int> width, height, maxDepth, threads;
  std::optional<float> minWeight, aaThreshold;
  std::optional<int> spp, aaDepth;
  std::optional<Antialiasing> aa;
  bool exrHalf = false;
  bool quiet = false;
  std::string statsFile;
  std::string aovs, crop, pixel, compare;
  double tolerance = 0.0;
  std::string backend = "embree";
  std::string triangleTest = "watertight";
  Precision precision = Precision::Float;
  BuildQuality embreeQuality = BuildQuality::Medium;
  bool embreeRobust = false;
  bool packets = true;   // Embree: coherent batches as 16-wide packets
  bool eyeLight = false;  // camera rays only, shaded k_d·|N·D|
  QuadraticForm sphereForm = QuadraticForm::Stable, cylinderForm = QuadraticForm::Stable;
  bool aovGiven = false;
  std::optional<int> gltfScene;
  std::string gltfCamera;
  RayOffset rayOffset = RayOffset::ErrorBound;
  float rayEpsilon = 1e-4f;
  float exposure = 0.0f;  // EV: radiance sources × 2^exposure
  FileAccess files;       // --allow-outside-paths
};

// Loads, renders and writes as the command says. Exit status: 0, or 3 when --compare finds pixels
// over the tolerance. Throws InputError for bad input and std::exception for anything else.
int runRender(const RenderCommand& command);

}  // namespace rt
