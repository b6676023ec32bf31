// A scene's budget of decoded texels. Every image a scene's files hold is charged from its header
// (PNG's IHDR, JPEG's frame header, the module's header read), before its texels are allocated:
// a 261 KB PNG of 16384 × 16384 zeros decodes to 4 GiB, and a few of them would take any machine.
#pragma once

#include <cstdint>
#include <string>

namespace rt {

// The default: 2^28 texels, 4 GiB of float RGBA: one image of the largest accepted size
// (kMaxImageDimension²), or 16 of 4096². `rt render --max-texels` sets another.
inline constexpr uint64_t kDefaultMaxTexels = uint64_t(1) << 28;

// While a scope is open on a thread, every image decoded on that thread is charged to its budget
// (with none open, each image is checked against kDefaultMaxTexels alone). loadScene opens one
// per scene and loadGltf one unless the thread has one open, which it then shares: the glTF
// objects of a JSON scene draw on the scene's one budget.
class TexelBudgetScope {
 public:
  explicit TexelBudgetScope(uint64_t maxTexels);
  ~TexelBudgetScope();
  TexelBudgetScope(const TexelBudgetScope&) = delete;
  TexelBudgetScope& operator=(const TexelBudgetScope&) = delete;

 private:
  bool outermost_;
};

// Charges an image of width × height texels (both positive) to the open budget. False, with the
// reason in error ("<format>: ..."), when that would take the charged total over the budget;
// nothing is charged then.
bool chargeTexels(const char* format, long width, long height, std::string& error);

}  // namespace rt
