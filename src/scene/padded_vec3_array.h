// A growable array of vec3 that always keeps one spare element after its last: Embree reads
// each vertex with a 16-byte load, so a shared float3 buffer must be readable 4 bytes past its end.
#pragma once

#include <cstddef>
#include <initializer_list>
#include <vector>

#include <glm/vec3.hpp>

namespace rt {

class PaddedVec3Array {
 public:
  PaddedVec3Array() : storage_(1, glm::vec3(0.0f)) {}
  PaddedVec3Array(std::initializer_list<glm::vec3> values) : storage_(values) {
    storage_.emplace_back(0.0f);
  }

  size_t size() const { return storage_.size() - 1; }
  bool empty() const { return size() == 0; }
  void reserve(size_t n) { storage_.reserve(n + 1); }
  void resize(size_t n) {
    storage_.resize(n + 1, glm::vec3(0.0f));
    storage_.back() = glm::vec3(0.0f);
  }
  void clear() { resize(0); }

  void push_back(const glm::vec3& v) {
    storage_.back() = v;
    storage_.emplace_back(0.0f);
  }
  template <class... Args>
  void emplace_back(Args&&... args) {
    push_back(glm::vec3(static_cast<Args&&>(args)...));
  }

  glm::vec3& operator[](size_t i) { return storage_[i]; }
  const glm::vec3& operator[](size_t i) const { return storage_[i]; }
  const glm::vec3& back() const { return storage_[size() - 1]; }
  const glm::vec3* data() const { return storage_.data(); }  // size() elements, then the spare
  auto begin() { return storage_.begin(); }
  auto end() { return storage_.end() - 1; }
  auto begin() const { return storage_.begin(); }
  auto end() const { return storage_.end() - 1; }

 private:
  std::vector<glm::vec3> storage_;
};

}  // namespace rt
