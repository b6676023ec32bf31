// The bench programs' command lines on CLI11, with each program's own range checks and messages.
// Numbers, WxH sizes and comma lists; --help; exit status 2 with a message on a bad command line.
#pragma once

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

namespace bench {

// The whole of `text` as a base-10 integer (strtol: leading blanks and a sign allowed) in [lo, hi].
inline std::optional<long> integerIn(const std::string& text, long lo, long hi) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (end == text.c_str() || *end != '\0' || v < lo || v > hi) return std::nullopt;
  return v;
}

// The whole of `text` as a number (strtod: 1e6 and 0.5 alike) in [lo, hi].
inline std::optional<double> numberIn(const std::string& text, double lo, double hi) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !(v >= lo && v <= hi)) return std::nullopt;
  return v;
}

// "WxH" (sscanf "%dx%d": nothing may follow) with both sides in [lo, hi] and multiples of
// `multiple`.
inline std::optional<std::pair<int, int>> sizeIn(const std::string& text, int lo, int hi,
                                                 int multiple = 1) {
  int w = 0, h = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w < lo || h < lo || w > hi ||
      h > hi || w % multiple != 0 || h % multiple != 0)
    return std::nullopt;
  return std::make_pair(w, h);
}

inline std::string defaultText(const std::string& v) { return v; }
inline std::string defaultText(int v) { return std::to_string(v); }
inline std::string defaultText(long v) { return std::to_string(v); }
inline std::string defaultText(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}
template <class T>
std::string defaultText(const std::vector<T>& v) {
  std::string out;
  for (const T& x : v) out += (out.empty() ? "" : ",") + defaultText(x);
  return out;
}

// A CLI11 app named for its program. A flag given twice keeps its last value.
class CommandLine {
 public:
  CommandLine(const std::string& name, const std::string& description) : app_(description, name) {
    app_.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  }

  CLI::App& app() { return app_; }

  // A value checked by `assign`, which parses the text into its target and says whether it could;
  // when it cannot, the command line is rejected with `message`.
  CLI::Option* checked(const std::string& flag, const std::string& help,
                       const std::string& typeName, const std::string& defaultValue,
                       const std::string& message, std::function<bool(const std::string&)> assign) {
    CLI::Option* option = app_.add_option_function<std::string>(
        flag,
        [assign = std::move(assign), message](const std::string& text) {
          if (!assign(text)) throw CLI::ValidationError(message);
        },
        help);
    option->type_name(typeName);
    if (!defaultValue.empty()) option->default_str(defaultValue);
    return option;
  }

  CLI::Option* text(const std::string& flag, std::string& target, const std::string& help,
                    const std::string& typeName = "TEXT") {
    return checked(flag, help, typeName, target, "", [&target](const std::string& v) {
      target = v;
      return true;
    });
  }

  // A base-10 integer in [lo, hi] (integerIn).
  CLI::Option* integer(const std::string& flag, int& target, long lo, long hi,
                       const std::string& message, const std::string& help) {
    return checked(flag, help, "N", defaultText(target), message,
                   [&target, lo, hi](const std::string& v) {
                     const auto n = integerIn(v, lo, hi);
                     if (n) target = int(*n);
                     return n.has_value();
                   });
  }

  // A number in [lo, hi] (numberIn), converted to T (an integer target truncates: 1e6, 2.5 → 2).
  template <class T>
  CLI::Option* number(const std::string& flag, T& target, double lo, double hi,
                      const std::string& message, const std::string& help,
                      const std::string& typeName = "N") {
    return checked(flag, help, typeName, defaultText(target), message,
                   [&target, lo, hi](const std::string& v) {
                     const auto n = numberIn(v, lo, hi);
                     if (n) target = T(*n);
                     return n.has_value();
                   });
  }

  // WxH into two integers (sizeIn).
  CLI::Option* size(const std::string& flag, int& width, int& height, int lo, int hi, int multiple,
                    const std::string& message, const std::string& help) {
    return checked(flag, help, "WxH", defaultText(width) + "x" + defaultText(height), message,
                   [&width, &height, lo, hi, multiple](const std::string& v) {
                     const auto s = sizeIn(v, lo, hi, multiple);
                     if (s) std::tie(width, height) = *s;
                     return s.has_value();
                   });
  }

  // A comma-separated list, each item checked by `item` (which returns its value or nothing); the
  // list replaces the default. A trailing comma adds nothing; an empty item is an error.
  template <class T>
  CLI::Option* list(const std::string& flag, std::vector<T>& target, const std::string& message,
                    std::function<std::optional<T>(const std::string&)> item,
                    const std::string& help) {
    return checked(flag, help, "N,N,...", defaultText(target), message,
                   [&target, item = std::move(item)](const std::string& v) {
                     std::vector<T> values;
                     std::stringstream ss(v);
                     for (std::string text; std::getline(ss, text, ',');) {
                       const std::optional<T> x = item(text);
                       if (!x) return false;
                       values.push_back(*x);
                     }
                     target = std::move(values);
                     return true;
                   });
  }

  // Parses argv: after --help, prints the usage and exits 0; on a bad command line prints
  // "NAME: what is wrong" and exits 2.
  void parse(int argc, char** argv) {
    try {
      app_.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
      std::exit(app_.exit(e));
    } catch (const CLI::CallForAllHelp& e) {
      std::exit(app_.exit(e));
    } catch (const CLI::ParseError& e) {
      std::fprintf(stderr, "%s: %s\nRun '%s --help' for usage.\n", app_.get_name().c_str(),
                   e.what(), app_.get_name().c_str());
      std::exit(2);  // CLI11's own codes are ≥ 100
    }
  }

 private:
  CLI::App app_;
};

}  // namespace bench
