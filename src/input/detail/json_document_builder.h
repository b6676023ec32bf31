// Builds a JSON document from a parser's events (nlohmann's SAX interface) in time linear in the
// text, and says where the parser is, for messages.
#pragma once

#include <cstddef>
#include <string>
#include <unordered_set>
#include <utility>
#include <vector>

#include "json_reader.h"

namespace rt {

// Containers nested deeper than this stop the parse (scene files nest five levels deep; a hostile
// file of a million '[' must not cost time or memory).
inline constexpr size_t kMaxJsonNesting = 64;

// An open object or array gathers its members in a buffer of its nesting level (kept from one
// container to the next) and becomes a value when it closes, its storage allocated once at its
// final size; members join an object without ordered_json's search for their key, duplicates
// being found here. A duplicate key or nesting deeper than kMaxJsonNesting stops the parse (the
// event returns false) and is kept in stop(); the levels say where the parser is, so that errors
// without a position (these, and number overflow) can still name the value.
class JsonDocumentBuilder {
 public:
  enum class Stop { None, DuplicateKey, TooDeep };

  explicit JsonDocumentBuilder(Json& root) : root_(root) {}

  bool null() { return place(Json(nullptr)); }
  bool boolean(bool value) { return place(Json(value)); }
  bool number_integer(Json::number_integer_t value) { return place(Json(value)); }
  bool number_unsigned(Json::number_unsigned_t value) { return place(Json(value)); }
  bool number_float(Json::number_float_t value, const std::string&) { return place(Json(value)); }
  bool string(std::string& value) { return place(Json(std::move(value))); }
  bool binary(Json::binary_t& value) { return place(Json(std::move(value))); }
  bool start_object(size_t) { return open(true); }
  bool start_array(size_t) { return open(false); }
  bool end_object();
  bool end_array();
  bool key(std::string& key);

  // Syntax errors and number overflow end the parse as nlohmann's own exceptions.
  template <class Exception>
  bool parse_error(size_t, const std::string&, const Exception& error) {
    throw error;
  }

  Stop stop() const { return stop_; }
  const std::string& lastKey() const;  // the duplicate key, after Stop::DuplicateKey

  // The JSON pointer of the value being parsed.
  std::string pointer() const;

 private:
  struct Level {
    bool isObject = false;
    bool hasKey = false;  // objects: `key` was read and its value is being parsed
    std::string key;
    std::vector<std::pair<std::string, Json>> members;  // objects
    std::vector<Json> elements;                         // arrays
    std::unordered_set<std::string> keys;               // objects past kKeysScannedLinearly members
  };

  bool open(bool isObject);
  bool place(Json&& value);  // a finished value joins the open container, or becomes the root
  bool seenBefore(Level& level) const;

  Json& root_;
  std::vector<Level> levels_;  // levels_[0, depth_) are open
  size_t depth_ = 0;
  Stop stop_ = Stop::None;
};

}  // namespace rt
