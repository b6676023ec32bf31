// The memory a render's images need, checked before any of it is allocated, and out-of-memory
// errors that say what was being done.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rt {

// The largest buffers of one render, in bytes: the float framebuffer, the first-hit AOVs, a
// --compare reference and the largest encoder buffer of the outputs (8-bit PNG rows, or the
// half-float copy for --exr-half; float EXR reads the framebuffer in place).
struct ImageMemory {
  uint64_t framebuffer = 0, aovs = 0, reference = 0, encoder = 0;
  std::string encoderWhat;  // "to encode the PNG"
  uint64_t total() const { return framebuffer + aovs + reference + encoder; }
};

struct ImageMemoryRequest {
  int width = 0, height = 0;
  bool aovs = false, reference = false, exrHalf = false;
  bool png = false, exr = false;  // the output formats
};

ImageMemory imageMemoryFor(const ImageMemoryRequest& request);

// What the process may still allocate: the least of the machine's memory, the cgroup's
// memory.max and what RLIMIT_AS and RLIMIT_DATA leave above the present use; `limit` says which.
uint64_t memoryAvailable(std::string& limit);

// std::runtime_error when `need` is more than memoryAvailable(): "the 32768x32768 image needs
// 12.0 GiB for its framebuffer and 3.0 GiB to encode the PNG (15.0 GiB), more than <limit>".
void checkImageMemory(const ImageMemoryRequest& request);

// "12.0 GiB", "512 MiB", "800 KiB".
std::string byteSize(uint64_t bytes);

// This process's peak resident memory: VmHWM of /proc/self/status, which starts afresh at exec;
// getrusage's ru_maxrss where /proc is missing (Linux carries ru_maxrss across fork and exec: a
// child of a 250 MB parent reports 250 MB however little it touched).
uint64_t peakResidentBytes();

// The error for std::bad_alloc during `stage` ("loading the scene"): names it and the peak
// resident memory reached.
std::runtime_error outOfMemoryDuring(const std::string& stage);

}  // namespace rt
