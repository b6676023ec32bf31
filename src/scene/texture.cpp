#include "texture.h"

#include <sys/mman.h>

#include <cstdlib>

namespace rt {

namespace {

constexpr size_t kHugePage = size_t(2) << 20;

}  // namespace

void* allocateTexelStorage(size_t bytes) {
  if (bytes < kHugePage) return ::operator new(bytes);
  if (bytes > size_t(-1) - kHugePage) throw std::bad_alloc();
  const size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
  void* storage = std::aligned_alloc(kHugePage, rounded);
  if (!storage) throw std::bad_alloc();
  madvise(storage, rounded, MADV_HUGEPAGE);  // a hint: without huge pages it changes nothing
  return storage;
}

void freeTexelStorage(void* storage, size_t bytes) noexcept {
  if (bytes < kHugePage)
    ::operator delete(storage);
  else
    std::free(storage);
}

}  // namespace rt
