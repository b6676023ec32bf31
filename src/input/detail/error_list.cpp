#include "error_list.h"

#include <algorithm>

namespace rt {

void ErrorList::throwIfAny() const {
  if (!errors_.empty()) stop(false);
}

void ErrorList::add(const InputError& error) {
  for (std::string& line : error.errors()) {
    // One mistake read twice (the camera's "from" is checked for the re-centring, then again as
    // the camera) is one error.
    if (std::find(errors_.begin(), errors_.end(), line) != errors_.end()) continue;
    if (errors_.size() == kMaxErrors) {
      stopped_ = true;
      stop(true);
    }
    errors_.push_back(std::move(line));
  }
}

void ErrorList::stop(bool more) const {
  std::string message;
  for (const std::string& line : errors_) message += (message.empty() ? "" : "\n") + line;
  if (more)
    message += "\n" + source_ + ": more errors follow; only the first " +
               std::to_string(kMaxErrors) + " are shown";
  throw InputError(message);
}

}  // namespace rt
