// Errors in what the user gave us (files, options): exit status 2. Each line of the message is one
// complete error ("<file>: <place>: <reason>"); a file with several mistakes gives several lines.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace rt {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}

  // The errors it carries, one per non-empty line of the message (a blank line, such as a
  // decoder's trailing newline, is no error of its own).
  std::vector<std::string> errors() const {
    std::vector<std::string> lines;
    const std::string message = what();
    for (size_t at = 0;;) {
      const size_t end = message.find('\n', at);
      std::string line = message.substr(at, end == std::string::npos ? end : end - at);
      if (!line.empty() || lines.empty()) lines.push_back(std::move(line));
      if (end == std::string::npos) return lines;
      at = end + 1;
    }
  }
};

}  // namespace rt
