#include "json_document_builder.h"

namespace rt {
namespace {

// An object with more members than this checks its keys for duplicates in a hash set; a smaller
// one compares against its members so far.
constexpr size_t kKeysScannedLinearly = 16;

// An array of more elements than this takes the builder's buffer as it is rather than a copy of
// exactly its size.
constexpr size_t kArrayBufferTaken = 1024;

}  // namespace

bool JsonDocumentBuilder::open(bool isObject) {
  if (depth_ >= kMaxJsonNesting) {
    stop_ = Stop::TooDeep;
    return false;
  }
  if (depth_ == levels_.size()) levels_.emplace_back();
  Level& level = levels_[depth_++];
  level.isObject = isObject;
  level.hasKey = false;
  return true;
}

bool JsonDocumentBuilder::place(Json&& value) {
  if (depth_ == 0) {
    root_ = std::move(value);
    return true;
  }
  Level& level = levels_[depth_ - 1];
  if (level.isObject) {
    level.members.emplace_back(std::move(level.key), std::move(value));
    level.hasKey = false;  // between members: errors belong to the object, not the last key
  } else {
    level.elements.push_back(std::move(value));
  }
  return true;
}

bool JsonDocumentBuilder::end_object() {
  Level& level = levels_[--depth_];
  Json object(Json::value_t::object);
  auto& members = static_cast<Json::object_t::Container&>(object.get_ref<Json::object_t&>());
  members.reserve(level.members.size());
  for (auto& [key, value] : level.members) members.emplace_back(std::move(key), std::move(value));
  level.members.clear();
  if (!level.keys.empty()) level.keys.clear();
  return place(std::move(object));
}

bool JsonDocumentBuilder::end_array() {
  Level& level = levels_[--depth_];
  Json array(Json::value_t::array);
  auto& elements = array.get_ref<Json::array_t&>();
  if (level.elements.size() > kArrayBufferTaken) {
    elements = std::move(level.elements);
  } else {
    elements.reserve(level.elements.size());
    for (Json& element : level.elements) elements.push_back(std::move(element));
  }
  level.elements.clear();
  return place(std::move(array));
}

// Whether the object's key just read repeats the key of one of its members.
bool JsonDocumentBuilder::seenBefore(Level& level) const {
  const auto& members = level.members;
  if (members.size() < kKeysScannedLinearly) {
    for (const auto& member : members)
      if (member.first == level.key) return true;
    return false;
  }
  if (level.keys.empty())
    for (const auto& member : members) level.keys.insert(member.first);
  return !level.keys.insert(level.key).second;
}

bool JsonDocumentBuilder::key(std::string& key) {
  Level& level = levels_[depth_ - 1];
  level.key = std::move(key);
  level.hasKey = true;
  if (!seenBefore(level)) return true;
  stop_ = Stop::DuplicateKey;
  return false;
}

const std::string& JsonDocumentBuilder::lastKey() const { return levels_[depth_ - 1].key; }

std::string JsonDocumentBuilder::pointer() const {
  std::string result;
  for (size_t i = 0; i < depth_; ++i) {
    const Level& level = levels_[i];
    if (level.isObject) {
      if (!level.hasKey) break;
      result = appendPointer(result, level.key);
    } else {
      result = appendPointer(result, std::to_string(level.elements.size()));
    }
  }
  return result;
}

}  // namespace rt
