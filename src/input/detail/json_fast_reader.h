// A reader of well-formed JSON several times faster than nlohmann's parser, for scene files:
// RapidJSON's SAX reader feeding the document builder.
#pragma once

#include <string_view>

#include "json_document_builder.h"

namespace rt {

// Feeds `builder` the events nlohmann's parser gives for `text` and returns true when the text is
// well-formed JSON that it reads exactly as nlohmann does: values parsed alike (an integer as
// int64 when negative and uint64 otherwise, a double when beyond those or written with a fraction
// or exponent, every conversion correctly rounded; strings with their escapes decoded and UTF-8
// checked to RFC 3629). Returns false, the document unfinished, at anything else (a syntax error,
// a number outside double's normal range, a lone UTF-16 surrogate escape, a byte-order mark, a
// text of 4 GiB) and when the builder stops the parse: nlohmann's parser is then to read the text,
// for its own messages and positions. The builder's stops come at the same event from either
// reader.
bool readWellFormedJson(std::string_view text, JsonDocumentBuilder& builder);

}  // namespace rt
