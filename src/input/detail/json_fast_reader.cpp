// RapidJSON's SAX reader (Debian's rapidjson-dev, header-only) with its events passed on to the
// builder. RapidJSON is included here alone: the rest of the project sees readWellFormedJson.
#include "json_fast_reader.h"

#include <rapidjson/memorystream.h>
#include <rapidjson/reader.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <system_error>

namespace rt {
namespace {

// UTF-8 checked as it is read (RFC 3629, the ranges nlohmann's lexer checks), numbers handed over
// as their text, to be converted as nlohmann converts them. Nesting needs no iterative parse: the
// builder stops at kMaxJsonNesting levels, so RapidJSON's recursion stays as shallow.
constexpr unsigned kRapidJsonFlags =
    rapidjson::kParseValidateEncodingFlag | rapidjson::kParseNumbersAsStringsFlag;

// A decoded string holds a UTF-16 surrogate (0xD800-0xDFFF as the bytes ED A0..BF ..) only from a
// `\u` escape of a lone low surrogate: RapidJSON 1.1.0 encodes it, nlohmann refuses it. (Encoded
// in the text, those bytes fail RapidJSON's UTF-8 check; a high surrogate without its low one is
// RapidJSON's error too.)
// (Scene files' strings are short: a loop is quicker than memchr's call.)
bool holdsSurrogate(const char* text, size_t length) {
  for (size_t i = 0; i + 1 < length; ++i)
    if (static_cast<unsigned char>(text[i]) == 0xED &&
        static_cast<unsigned char>(text[i + 1]) >= 0xA0)
      return true;
  return false;
}

// Passes RapidJSON's events to the builder. A value that nlohmann would read otherwise (a number
// beyond double, a lone surrogate) returns false, as does a stop of the builder's: RapidJSON then
// ends the parse.
class BuilderEvents : public rapidjson::BaseReaderHandler<rapidjson::UTF8<>, BuilderEvents> {
 public:
  explicit BuilderEvents(JsonDocumentBuilder& builder) : builder_(builder) {}

  bool Default() { return false; }  // the typed number events, which kRapidJsonFlags replaces
  bool Null() { return builder_.null(); }
  bool Bool(bool value) { return builder_.boolean(value); }
  bool RawNumber(const char* text, rapidjson::SizeType length, bool) {
    return number(text, text + length);
  }
  bool String(const char* text, rapidjson::SizeType length, bool) {
    if (holdsSurrogate(text, length)) return false;
    text_.assign(text, length);
    return builder_.string(text_);
  }
  bool Key(const char* text, rapidjson::SizeType length, bool) {
    if (holdsSurrogate(text, length)) return false;
    text_.assign(text, length);
    return builder_.key(text_);
  }
  bool StartObject() { return builder_.start_object(size_t(-1)); }
  bool EndObject(rapidjson::SizeType) { return builder_.end_object(); }
  bool StartArray() { return builder_.start_array(size_t(-1)); }
  bool EndArray(rapidjson::SizeType) { return builder_.end_array(); }

 private:
  // A number's text (well-formed: RapidJSON checked it) as nlohmann reads it: without a fraction
  // or exponent, int64 when negative and uint64 otherwise; a double (correctly rounded) when
  // beyond those or written with a fraction or exponent.
  bool number(const char* begin, const char* end) {
    const bool integer =
        std::none_of(begin, end, [](char c) { return c == '.' || c == 'e' || c == 'E'; });
    if (integer && *begin == '-') {
      int64_t v;
      if (const auto r = std::from_chars(begin, end, v); r.ec == std::errc() && r.ptr == end)
        return builder_.number_integer(v);
    } else if (integer) {
      uint64_t v;
      if (const auto r = std::from_chars(begin, end, v); r.ec == std::errc() && r.ptr == end)
        return builder_.number_unsigned(v);
    }
    double d;  // also an integer beyond 64 bits, as nlohmann reads it
    const auto r = std::from_chars(begin, end, d);
    if (r.ec != std::errc() || r.ptr != end || !std::isfinite(d)) return false;
    return builder_.number_float(d, text_);
  }

  JsonDocumentBuilder& builder_;
  std::string text_;  // the string being passed on
};

}  // namespace

bool readWellFormedJson(std::string_view text, JsonDocumentBuilder& builder) {
  if (text.size() >= std::numeric_limits<rapidjson::SizeType>::max()) return false;
  rapidjson::MemoryStream stream(text.data(), text.size());
  BuilderEvents events(builder);
  rapidjson::Reader reader;
  // A NUL byte outside a string ends the text for RapidJSON as for nlohmann.
  return !reader.Parse<kRapidJsonFlags>(stream, events).IsError();
}

}  // namespace rt
