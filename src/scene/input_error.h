// Errors in what the user gave us (files, options): reported as one line, exit status 2.
#pragma once

#include <stdexcept>
#include <string>

namespace rt {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace rt
