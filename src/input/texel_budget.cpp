#include "texel_budget.h"

namespace rt {

namespace {

struct OpenBudget {
  bool open = false;
  uint64_t limit = kDefaultMaxTexels;
  uint64_t charged = 0;
};

thread_local OpenBudget openBudget;

}  // namespace

TexelBudgetScope::TexelBudgetScope(uint64_t maxTexels) : outermost_(!openBudget.open) {
  if (outermost_) openBudget = {true, maxTexels, 0};
}

TexelBudgetScope::~TexelBudgetScope() {
  if (outermost_) openBudget = {};
}

bool chargeTexels(const char* format, long width, long height, std::string& error) {
  const uint64_t texels = uint64_t(width) * uint64_t(height);  // each at most 2^31
  const uint64_t charged = openBudget.open ? openBudget.charged : 0;
  if (texels <= openBudget.limit && charged <= openBudget.limit - texels) {
    if (openBudget.open) openBudget.charged = charged + texels;
    return true;
  }
  error = std::string(format) + ": its " + std::to_string(width) + " x " + std::to_string(height) +
          " texels would bring the scene's images to " + std::to_string(charged + texels) +
          " texels, over the budget of " + std::to_string(openBudget.limit) +
          " (rt render --max-texels)";
  return false;
}

}  // namespace rt
