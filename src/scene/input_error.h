// Errors in what the user gave us (files, options): exit status 2. Each line of the message is one
// complete error ("<file>: <place>: <reason>"); a file with several mistakes gives several lines.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace rt {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}

  // The errors it carries, one per line of the message.
  std::vector<std::string> errors() const {
    std::vector<std::string> lines;
    const std::string message = what();
    for (size_t at = 0;;) {
      const size_t end = message.find('\n', at);
      lines.push_back(message.substr(at, end == std::string::npos ? end : end - at));
      if (end == std::string::npos) return lines;
      at = end + 1;
    }
  }
};

}  // namespace rt
