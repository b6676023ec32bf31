// `rt render`: what the command line asked for, held in the library's own option structs, and
// running it.
#pragma once

#include <filesystem>
#include <optional>
#include <vector>

#include "gltf_loader.h"
#include "image_output.h"
#include "make_intersector.h"
#include "renderer.h"
#include "scene.h"
#include "scene_overrides.h"

namespace rt {

struct RenderCommand {
  std::filesystem::path scene;
  std::vector<std::filesystem::path> outputs;  // empty: out/<scene name>.png
  SceneOverrides overrides;
  GltfLoadOptions load;  // its file access applies to JSON scenes too
  BackendOptions backend;
  std::optional<int> threads;  // rendering and the BVH build; absent: every core
  // AOVs, crop and shading; the progress bar is decided at run time
  RenderOptions render;
  ImageWriteOptions write;             // its aovs pointer is set once the render has them
  std::optional<PixelPosition> pixel;  // trace this pixel's ray tree instead of rendering
  std::filesystem::path compare;       // a reference EXR, or empty
  double tolerance = 0.0;
  std::filesystem::path statsFile;  // --stats, or empty
  bool quiet = false;
  bool coordinatorOnly = false;  // under mpirun: rank 0 renders no tile (distributed_render.h)
};

class Communicator;

// Loads, renders and writes as the command says. Exit status: 0, or 3 when --compare finds pixels
// over the tolerance. Throws InputError for bad input and std::exception for anything else.
int runRender(const RenderCommand& command);

// The same render shared by the ranks of `comm` (distributed_render.h): every failure before
// rendering is settled among the ranks, rank 0 printing the one message, and the status every
// rank exits with returned; rank 0 alone writes outputs and reports. Throws only for a failure
// after the settlement (the caller ends the job).
int runRender(const RenderCommand& command, Communicator& comm);

}  // namespace rt
