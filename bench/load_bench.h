// What rt_load_bench's parent (load_bench.cpp) and its child processes (load_child.cpp) share.
#pragma once

#include <filesystem>
#include <string>

namespace load {

namespace fs = std::filesystem;

// One child's measurement of `kind` (gltf, bare, obj, obj-mesh or tinyobj) on DATA/NAME.*, under
// `threads` threads, printed on stdout as "key value" lines. Returns the exit status.
int childMain(const std::string& kind, int threads, const fs::path& data, const std::string& name);

}  // namespace load
