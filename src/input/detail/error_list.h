// The errors of one scene file, gathered so that a file with several mistakes reports each: every
// part of the file that can be checked on its own (a section, a material, a light, an object) is
// read under attempt(), and its InputError joins the list instead of ending the load.
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "input_error.h"

namespace rt {

class ErrorList {
 public:
  // At most this many errors are reported; the load stops at the next one.
  static constexpr size_t kMaxErrors = 20;

  explicit ErrorList(std::string source) : source_(std::move(source)) {}

  // Runs `read`; an InputError it throws is recorded (each line of it as one error) and false is
  // returned. Once the list is full, the next error ends the load with the list.
  template <class Read>
  bool attempt(Read&& read) {
    try {
      read();
      return true;
    } catch (const InputError& e) {
      if (stopped_) throw;  // the full list, from an attempt nested in this one
      add(e);
      return false;
    }
  }

  bool empty() const { return errors_.empty(); }

  // Throws the errors recorded, one per line (a single error's message exactly as it was).
  void throwIfAny() const;

 private:
  void add(const InputError& error);
  [[noreturn]] void stop(bool more) const;

  std::string source_;
  std::vector<std::string> errors_;
  bool stopped_ = false;
};

}  // namespace rt
