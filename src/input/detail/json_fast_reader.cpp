#include "json_fast_reader.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <system_error>

namespace rt {
namespace {

class WellFormedJsonReader {
 public:
  WellFormedJsonReader(std::string_view text, JsonDocumentBuilder& builder)
      : p_(text.data()), end_(text.data() + text.size()), builder_(builder) {}

  bool read() {
    skipSpace();
    if (!value()) return false;
    skipSpace();
    return p_ == end_;
  }

 private:
  void skipSpace() {
    while (p_ != end_ && (*p_ == ' ' || *p_ == '\n' || *p_ == '\r' || *p_ == '\t')) ++p_;
  }
  bool at(char c) const { return p_ != end_ && *p_ == c; }
  bool digit() const { return p_ != end_ && *p_ >= '0' && *p_ <= '9'; }
  bool digits() {  // one or more
    if (!digit()) return false;
    while (digit()) ++p_;
    return true;
  }

  bool value() {
    if (p_ == end_) return false;
    switch (*p_) {
      case '{': return object();
      case '[': return array();
      case '"': return string(text_) && builder_.string(text_);
      case 't': return literal("true") && builder_.boolean(true);
      case 'f': return literal("false") && builder_.boolean(false);
      case 'n': return literal("null") && builder_.null();
      default: return number();
    }
  }

  bool literal(std::string_view word) {
    if (size_t(end_ - p_) < word.size() || std::string_view(p_, word.size()) != word) return false;
    p_ += word.size();
    return true;
  }

  bool object() {
    ++p_;
    if (!builder_.start_object(size_t(-1))) return false;
    skipSpace();
    if (at('}')) {
      ++p_;
      return builder_.end_object();
    }
    for (;;) {
      if (!at('"') || !string(text_)) return false;
      if (!builder_.key(text_)) return false;
      skipSpace();
      if (!at(':')) return false;
      ++p_;
      skipSpace();
      if (!value()) return false;
      skipSpace();
      if (at('}')) {
        ++p_;
        return builder_.end_object();
      }
      if (!at(',')) return false;
      ++p_;
      skipSpace();
    }
  }

  bool array() {
    ++p_;
    if (!builder_.start_array(size_t(-1))) return false;
    skipSpace();
    if (at(']')) {
      ++p_;
      return builder_.end_array();
    }
    for (;;) {
      if (!value()) return false;
      skipSpace();
      if (at(']')) {
        ++p_;
        return builder_.end_array();
      }
      if (!at(',')) return false;
      ++p_;
      skipSpace();
    }
  }

  bool number() {
    const char* start = p_;
    if (at('-')) ++p_;
    if (at('0'))
      ++p_;
    else if (!digits())
      return false;
    bool integer = true;
    if (at('.')) {
      ++p_;
      integer = false;
      if (!digits()) return false;
    }
    if (at('e') || at('E')) {
      ++p_;
      integer = false;
      if (at('+') || at('-')) ++p_;
      if (!digits()) return false;
    }
    if (integer && *start == '-') {
      int64_t v;
      if (const auto r = std::from_chars(start, p_, v); r.ec == std::errc() && r.ptr == p_)
        return builder_.number_integer(v);
    } else if (integer) {
      uint64_t v;
      if (const auto r = std::from_chars(start, p_, v); r.ec == std::errc() && r.ptr == p_)
        return builder_.number_unsigned(v);
    }
    double d;  // also an integer beyond 64 bits, as nlohmann reads it
    const auto r = std::from_chars(start, p_, d);
    if (r.ec != std::errc() || r.ptr != p_ || !std::isfinite(d)) return false;
    return builder_.number_float(d, text_);
  }

  // A string's characters into `out`; the escapes decoded, UTF-8 checked as nlohmann checks it.
  bool string(std::string& out) {
    ++p_;  // the opening quote
    out.clear();
    for (;;) {
      const char* run = p_;
      while (p_ != end_ && static_cast<unsigned char>(*p_) >= 0x20 &&
             static_cast<unsigned char>(*p_) < 0x80 && *p_ != '"' && *p_ != '\\')
        ++p_;
      out.append(run, p_);
      if (p_ == end_) return false;
      const auto c = static_cast<unsigned char>(*p_);
      if (c == '"') {
        ++p_;
        return true;
      }
      if (c < 0x20) return false;  // a control character
      if (!(c == '\\' ? escape(out) : utf8(out))) return false;
    }
  }

  bool escape(std::string& out) {
    if (end_ - p_ < 2) return false;
    const char c = p_[1];
    p_ += 2;
    switch (c) {
      case '"': out += '"'; return true;
      case '\\': out += '\\'; return true;
      case '/': out += '/'; return true;
      case 'b': out += '\b'; return true;
      case 'f': out += '\f'; return true;
      case 'n': out += '\n'; return true;
      case 'r': out += '\r'; return true;
      case 't': out += '\t'; return true;
      case 'u': break;
      default: return false;
    }
    if (end_ - p_ < 4) return false;
    unsigned code = 0;
    for (int i = 0; i < 4; ++i, ++p_) {
      const char h = *p_;
      const int d = h >= '0' && h <= '9'   ? h - '0'
                    : h >= 'a' && h <= 'f' ? h - 'a' + 10
                    : h >= 'A' && h <= 'F' ? h - 'A' + 10
                                           : -1;
      if (d < 0) return false;
      code = code * 16 + unsigned(d);
    }
    if (code >= 0xD800 && code <= 0xDFFF) return false;  // surrogates: left to nlohmann
    if (code < 0x80) {
      out += char(code);
    } else if (code < 0x800) {
      out += char(0xC0 | (code >> 6));
      out += char(0x80 | (code & 0x3F));
    } else {
      out += char(0xE0 | (code >> 12));
      out += char(0x80 | ((code >> 6) & 0x3F));
      out += char(0x80 | (code & 0x3F));
    }
    return true;
  }

  // One multi-byte UTF-8 character, its bytes in the ranges of RFC 3629 (as nlohmann's lexer).
  bool utf8(std::string& out) {
    const auto lead = static_cast<unsigned char>(*p_);
    unsigned char low = 0x80, high = 0xBF;  // the second byte's range
    int length;
    if (lead >= 0xC2 && lead <= 0xDF) {
      length = 2;
    } else if (lead >= 0xE0 && lead <= 0xEF) {
      length = 3;
      if (lead == 0xE0) low = 0xA0;
      if (lead == 0xED) high = 0x9F;
    } else if (lead >= 0xF0 && lead <= 0xF4) {
      length = 4;
      if (lead == 0xF0) low = 0x90;
      if (lead == 0xF4) high = 0x8F;
    } else {
      return false;
    }
    if (end_ - p_ < length) return false;
    for (int i = 1; i < length; ++i) {
      const auto b = static_cast<unsigned char>(p_[i]);
      if (b < (i == 1 ? low : 0x80) || b > (i == 1 ? high : 0xBF)) return false;
    }
    out.append(p_, size_t(length));
    p_ += length;
    return true;
  }

  const char* p_;
  const char* end_;
  JsonDocumentBuilder& builder_;
  std::string text_;  // the string being read
};

}  // namespace

bool readWellFormedJson(std::string_view text, JsonDocumentBuilder& builder) {
  return WellFormedJsonReader(text, builder).read();
}

}  // namespace rt
