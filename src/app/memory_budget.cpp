#include "memory_budget.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

#include "aov.h"
#include "color.h"

namespace rt {

namespace {

// The process's virtual size and data size (with stack), from /proc/self/statm.
bool currentUse(uint64_t& virtualBytes, uint64_t& dataBytes) {
  std::ifstream statm("/proc/self/statm");
  uint64_t size = 0, resident = 0, shared = 0, text = 0, lib = 0, data = 0;
  if (!(statm >> size >> resident >> shared >> text >> lib >> data)) return false;
  const uint64_t page = uint64_t(::sysconf(_SC_PAGESIZE));
  virtualBytes = size * page;
  dataBytes = data * page;
  return true;
}

// What `resource`'s soft limit leaves above `used`; nothing when unlimited.
void leaveUnder(int resource, uint64_t used, const char* name, uint64_t& available,
                std::string& limit) {
  rlimit lim{};
  if (::getrlimit(resource, &lim) != 0 || lim.rlim_cur == RLIM_INFINITY) return;
  const uint64_t left = uint64_t(lim.rlim_cur) > used ? uint64_t(lim.rlim_cur) - used : 0;
  if (left < available) {
    available = left;
    limit = "the " + byteSize(left) + " that " + name + " (" + byteSize(lim.rlim_cur) + ") leaves";
  }
}

}  // namespace

std::string byteSize(uint64_t bytes) {
  char buffer[32];
  const double b = double(bytes);
  if (bytes >= (uint64_t(1) << 30))
    std::snprintf(buffer, sizeof buffer, "%.1f GiB", b / double(uint64_t(1) << 30));
  else if (bytes >= (uint64_t(1) << 20))
    std::snprintf(buffer, sizeof buffer, "%.0f MiB", b / double(uint64_t(1) << 20));
  else
    std::snprintf(buffer, sizeof buffer, "%.0f KiB", b / 1024.0);
  return buffer;
}

ImageMemory imageMemoryFor(const ImageMemoryRequest& r) {
  const uint64_t pixels = uint64_t(std::max(r.width, 0)) * uint64_t(std::max(r.height, 0));
  ImageMemory m;
  m.framebuffer = pixels * sizeof(Color);
  if (r.aovs) m.aovs = pixels * sizeof(PixelAov);
  if (r.reference) m.reference = pixels * sizeof(Color);
  const uint64_t png = r.png ? pixels * 3 + uint64_t(std::max(r.height, 0)) * sizeof(void*) : 0;
  const uint64_t half = r.exr && r.exrHalf ? pixels * 3 * 2 : 0;
  m.encoder = std::max(png, half);
  if (m.encoder > 0) m.encoderWhat = png >= half ? "to encode the PNG" : "for the half-float EXR";
  return m;
}

uint64_t memoryAvailable(std::string& limit) {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  uint64_t available = pages > 0 && page > 0 ? uint64_t(pages) * uint64_t(page) : UINT64_MAX;
  limit = "the " + byteSize(available) + " of memory this machine has";
  if (std::ifstream cgroup("/sys/fs/cgroup/memory.max"); cgroup) {
    uint64_t max = 0;
    if (cgroup >> max && max < available) {
      available = max;
      limit = "the " + byteSize(max) + " its control group allows (memory.max)";
    }
  }
  uint64_t virtualBytes = 0, dataBytes = 0;
  if (currentUse(virtualBytes, dataBytes)) {
    leaveUnder(RLIMIT_AS, virtualBytes, "RLIMIT_AS", available, limit);
    leaveUnder(RLIMIT_DATA, dataBytes, "RLIMIT_DATA", available, limit);
  }
  return available;
}

void checkImageMemory(const ImageMemoryRequest& request) {
  const ImageMemory m = imageMemoryFor(request);
  std::string limit;
  if (m.total() <= memoryAvailable(limit)) return;
  std::string parts = byteSize(m.framebuffer) + " for its framebuffer";
  if (m.aovs) parts += ", " + byteSize(m.aovs) + " for the AOVs";
  if (m.reference) parts += ", " + byteSize(m.reference) + " for the --compare reference";
  if (m.encoder) parts += " and " + byteSize(m.encoder) + " " + m.encoderWhat;
  throw std::runtime_error("the " + std::to_string(request.width) + "x" +
                           std::to_string(request.height) + " image needs " + parts + " (" +
                           byteSize(m.total()) + "), more than " + limit +
                           "; choose a smaller --width and --height");
}

uint64_t peakResidentBytes() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stoull(line.substr(6)) * 1024;  // "… kB"
  rusage usage{};
  return ::getrusage(RUSAGE_SELF, &usage) == 0 ? uint64_t(usage.ru_maxrss) * 1024 : 0;
}

std::runtime_error outOfMemoryDuring(const std::string& stage) {
  const uint64_t peak = peakResidentBytes();
  return std::runtime_error("out of memory while " + stage +
                            (peak ? " (peak resident memory " + byteSize(peak) + ")" : ""));
}

}  // namespace rt
