// The names an enumeration is spelled with in scene files and on the command line: one table per
// enumeration, next to it, read by the JSON reader, the command line and its --help alike.
#pragma once

#include <iterator>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

namespace rt {

template <class Enum>
struct EnumName {
  std::string_view name;
  Enum value;
};

// A table's enumeration: kXNames is an array of EnumName<X>.
template <class Names>
using EnumOf = std::remove_cvref_t<decltype(std::declval<const Names&>()[0].value)>;

// The value spelled `name` (exactly, case-sensitive), or nullopt.
template <class Names>
std::optional<EnumOf<Names>> enumFromName(const Names& names, std::string_view name) {
  for (const auto& n : names)
    if (n.name == name) return n.value;
  return std::nullopt;
}

// How `value` is spelled ("" for a value the table does not list).
template <class Names>
std::string_view nameOf(const Names& names, EnumOf<Names> value) {
  for (const auto& n : names)
    if (n.value == value) return n.name;
  return "";
}

// Every name, each between `quote`s, the last two joined by `last` and the others by `separator`:
// "a", "b" or "c" for messages, a|b|c for --help.
template <class Names>
std::string joinNames(const Names& names, std::string_view separator = "|",
                      std::string_view last = "|", std::string_view quote = "") {
  const size_t count = std::size(names);
  std::string out;
  for (size_t i = 0; i < count; ++i) {
    if (i > 0) out += i + 1 == count ? last : separator;
    out += quote;
    out += names[i].name;
    out += quote;
  }
  return out;
}

}  // namespace rt
