#include "terminal_text.h"

#include <algorithm>
#include <cstdio>

namespace rt {

namespace {

// The length of the valid UTF-8 sequence starting at text[at] (2 to 4), or 0 if there is none.
size_t utf8SequenceLength(std::string_view text, size_t at) {
  const auto byte = [&](size_t i) { return static_cast<unsigned char>(text[i]); };
  const unsigned char lead = byte(at);
  size_t length = 0;
  unsigned char low = 0x80, high = 0xBF;  // the second byte's range
  if (lead >= 0xC2 && lead <= 0xDF) {
    length = 2;
  } else if (lead >= 0xE0 && lead <= 0xEF) {
    length = 3;
    if (lead == 0xE0) low = 0xA0;   // no overlong forms
    if (lead == 0xED) high = 0x9F;  // no surrogates
  } else if (lead >= 0xF0 && lead <= 0xF4) {
    length = 4;
    if (lead == 0xF0) low = 0x90;
    if (lead == 0xF4) high = 0x8F;  // nothing past U+10FFFF
  } else {
    return 0;
  }
  if (at + length > text.size() || byte(at + 1) < low || byte(at + 1) > high) return 0;
  for (size_t i = 2; i < length; ++i)
    if ((byte(at + i) & 0xC0) != 0x80) return 0;
  return length;
}

std::string hexEscape(const char* form, unsigned value) {
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, form, value);
  return buffer;
}

std::string controlEscape(unsigned char c) {
  switch (c) {
    case 0x07: return "\\a";
    case 0x08: return "\\b";
    case 0x09: return "\\t";
    case 0x0A: return "\\n";
    case 0x0B: return "\\v";
    case 0x0C: return "\\f";
    case 0x0D: return "\\r";
    case 0x1B: return "\\e";
    default: return hexEscape("\\x%02X", c);
  }
}

}  // namespace

std::string printable(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (size_t at = 0; at < text.size();) {
    const auto c = static_cast<unsigned char>(text[at]);
    if (c < 0x20 || c == 0x7F) {
      out += controlEscape(c);
      ++at;
    } else if (c < 0x80) {
      out += char(c);
      ++at;
    } else if (const size_t n = utf8SequenceLength(text, at); n == 0) {
      out += hexEscape("\\x%02X", c);
      ++at;
    } else if (c == 0xC2 && static_cast<unsigned char>(text[at + 1]) < 0xA0) {
      out += hexEscape("\\u%04X", static_cast<unsigned char>(text[at + 1]));  // C1 control
      at += 2;
    } else {
      out.append(text.substr(at, n));
      at += n;
    }
  }
  return out;
}

std::vector<std::string> printableLines(std::string_view text) {
  std::vector<std::string> lines;
  for (size_t at = 0; at <= text.size();) {
    const size_t end = std::min(text.find('\n', at), text.size());
    if (end > at || (lines.empty() && end == text.size()))
      lines.push_back(printable(text.substr(at, end - at)));
    at = end + 1;
  }
  return lines;
}

}  // namespace rt
