#include "obj_scan.h"

#include <algorithm>
#include <unordered_map>

#include "input_error.h"

namespace rt::obj {
namespace {

bool isBlank(char ch) { return ch == ' ' || ch == '\t'; }

// Where the line starting at `at` ends, as tinyobjloader splits lines: at '\n', '\r' or "\r\n";
// `next` is where the following line starts.
size_t objLineEnd(std::string_view text, size_t at, size_t& next) {
  size_t end = at;
  while (end < text.size() && text[end] != '\n' && text[end] != '\r') ++end;
  next = end + (end + 1 < text.size() && text[end] == '\r' && text[end + 1] == '\n' ? 2 : 1);
  return end;
}

// One index field as tinyobjloader reads it (atoi at `i`: blanks, a sign, digits). atoi wraps
// values beyond int: refuse those here, naming the line, before it can turn 4294967299 into a
// valid-looking 3.
int64_t readIndex(std::string_view text, size_t i, size_t end, size_t line,
                  const std::string& name) {
  while (i < end && (isBlank(text[i]) || text[i] == '\v' || text[i] == '\f')) ++i;
  const size_t start = i;
  bool negative = false;
  if (i < end && (text[i] == '-' || text[i] == '+')) negative = text[i++] == '-';
  int64_t value = 0;
  bool tooLarge = false;
  while (i < end && text[i] >= '0' && text[i] <= '9') {
    value = value * 10 + (text[i] - '0');
    if (value > INT32_MAX) tooLarge = true, value = INT32_MAX;
    ++i;
  }
  if (tooLarge)
    throw InputError(name + ":" + std::to_string(line) + ": face index " +
                     std::string(text.substr(start, std::min<size_t>(i - start, 24))) +
                     " out of range");
  return negative ? -value : value;
}

// Where tinyobjloader's strcspn(token, "/ \t\r") stops.
size_t fieldEnd(std::string_view text, size_t i, size_t end) {
  while (i < end && text[i] != '/' && !isBlank(text[i]) && text[i] != '\r') ++i;
  return i;
}

// A texture coordinate ("vt") or normal ("vn") index checked against the lines read so far
// (a relative index) or, for the largest absolute index, against the file's count at its end.
struct AttributeIndices {
  const char* what;     // "texture coordinate", "normal"
  size_t count = 0;     // lines read so far
  int64_t largest = 0;  // the largest absolute index (1-based), and its line
  size_t largestLine = 0;

  // False for index 0, which tinyobjloader refuses itself with the line.
  bool check(int64_t index, size_t line, const std::string& name) {
    if (index == 0) return false;
    if (index < 0 && -index > int64_t(count))
      throw InputError(name + ":" + std::to_string(line) + ": relative " + what + " index " +
                       std::to_string(index) + " points before the first one (" +
                       std::to_string(count) + " so far)");
    if (index > largest) largest = index, largestLine = line;
    return true;
  }
  void checkLargest(const std::string& name) const {
    if (largest > int64_t(count))
      throw InputError(name + ":" + std::to_string(largestLine) + ": " + what + " index " +
                       std::to_string(largest) + " out of range (" + std::to_string(count) + " " +
                       what + "s)");
  }
};

// The face vertices from `i` to `end`, as tinyobjloader's parseTriple reads them ("v", "v/t",
// "v//n", "v/t/n"): the count of vertices, each vt and vn index checked. Stops at an index 0,
// which tinyobjloader reports.
size_t scanFace(std::string_view text, size_t i, size_t end, size_t line, const std::string& name,
                AttributeIndices& vt, AttributeIndices& vn) {
  size_t vertices = 0;
  while (i < end && text[i] != '\r') {
    if (readIndex(text, i, end, line, name) == 0) break;
    ++vertices;
    i = fieldEnd(text, i, end);
    if (i < end && text[i] == '/') {
      ++i;
      if (i < end && text[i] == '/') {
        ++i;
        if (!vn.check(readIndex(text, i, end, line, name), line, name)) break;
        i = fieldEnd(text, i, end);
      } else {
        if (!vt.check(readIndex(text, i, end, line, name), line, name)) break;
        i = fieldEnd(text, i, end);
        if (i < end && text[i] == '/') {
          ++i;
          if (!vn.check(readIndex(text, i, end, line, name), line, name)) break;
          i = fieldEnd(text, i, end);
        }
      }
    }
    while (i < end && (isBlank(text[i]) || text[i] == '\r')) ++i;
  }
  return vertices;
}

// A usemtl name: the rest of the line without surrounding blanks (as newmtl's in the .mtl).
std::string restOfLine(std::string_view text, size_t i, size_t end) {
  while (i < end && isBlank(text[i])) ++i;
  while (end > i && isBlank(text[end - 1])) --end;
  return std::string(text.substr(i, end - i));
}

// usemtl and mtllib lines, into the scan.
struct MaterialLines {
  const std::string& name;
  ObjScan& scan;
  std::unordered_map<std::string, uint32_t> slots{};
  std::unordered_map<std::string, size_t> libraries{};

  void use(std::string material, size_t line) {
    auto it = slots.find(material);
    if (it == slots.end()) {
      if (slots.size() == kMaxObjMaterials)
        throw InputError(name + ":" + std::to_string(line) + ": more than " +
                         std::to_string(kMaxObjMaterials) + " materials");
      it = slots.emplace(material, uint32_t(scan.materialNames.size())).first;
      scan.materialNames.push_back(std::move(material));
    }
    std::vector<MaterialRun>& runs = scan.runs;
    if (!runs.empty() && runs.back().firstFace == scan.faces)
      runs.back().slot = it->second;  // no face used the previous one
    else if (runs.empty() || runs.back().slot != it->second)
      runs.push_back({scan.faces, it->second});
  }
  void library(std::string_view text, size_t i, size_t end, size_t line) {
    while (i < end) {
      while (i < end && isBlank(text[i])) ++i;
      const size_t start = i;
      while (i < end && !isBlank(text[i])) ++i;
      if (i == start) break;
      std::string file(text.substr(start, i - start));
      if (!libraries.emplace(file, line).second) continue;
      if (scan.libraries.size() == kMaxObjLibraries)
        throw InputError(name + ":" + std::to_string(line) + ": more than " +
                         std::to_string(kMaxObjLibraries) + " mtllib files");
      scan.libraries.push_back({std::move(file), line});
    }
  }
};

bool startsWith(std::string_view text, size_t i, size_t end, std::string_view word) {
  return end - i >= word.size() && text.substr(i, word.size()) == word;
}

}  // namespace

ObjScan scanObj(std::string_view text, const std::string& name, bool materials) {
  ObjScan scan;
  AttributeIndices vt{"texture coordinate"}, vn{"normal"};
  MaterialLines lines{name, scan};
  size_t line = 1;
  for (size_t at = 0, next = 0; at < text.size(); at = next, ++line) {
    size_t end = objLineEnd(text, at, next);
    // tinyobjloader reads each line as a C string: up to a NUL
    end = size_t(
        std::find(text.begin() + std::ptrdiff_t(at), text.begin() + std::ptrdiff_t(end), '\0') -
        text.begin());
    size_t i = at;
    while (i < end && isBlank(text[i])) ++i;
    if (i + 1 >= end) continue;
    const char c0 = text[i], c1 = text[i + 1];
    const bool blank2 = i + 2 < end && isBlank(text[i + 2]);
    if (c0 == 'v' && c1 == 'n' && blank2) {
      ++vn.count;
    } else if (c0 == 'v' && c1 == 't' && blank2) {
      ++vt.count;
    } else if (c0 == 'f' && isBlank(c1)) {
      // tinyobjloader skips "f" and the blank, then blanks
      i += 2;
      while (i < end && isBlank(text[i])) ++i;
      const size_t vertices = scanFace(text, i, end, line, name, vt, vn);
      if (vertices > 255) scan.large.push_back({scan.faces, vertices});
      if (vertices >= 3) ++scan.faces;
    } else if (materials && startsWith(text, i, end, "usemtl")) {
      lines.use(restOfLine(text, i + 6, end), line);
    } else if (materials && startsWith(text, i, end, "mtllib") && i + 6 < end &&
               isBlank(text[i + 6])) {
      lines.library(text, i + 7, end, line);
    }
  }
  vt.checkLargest(name);
  vn.checkLargest(name);
  return scan;
}

void commentOutVertexWeights(std::span<char> text) {
  const std::string_view view(text.data(), text.size());
  for (size_t at = 0, next = 0; at < text.size(); at = next) {
    const size_t end = objLineEnd(view, at, next);
    size_t i = at;
    while (i < end && isBlank(text[i])) ++i;
    if (i + 2 < end && text[i] == 'v' && text[i + 1] == 'w' && isBlank(text[i + 2])) text[i] = '#';
  }
}

size_t normalLine(std::string_view text, size_t index) {
  size_t line = 1, seen = 0;
  for (size_t at = 0, next = 0; at < text.size(); at = next, ++line) {
    const size_t end = objLineEnd(text, at, next);
    size_t i = at;
    while (i < end && isBlank(text[i])) ++i;
    if (i + 2 < end && text[i] == 'v' && text[i + 1] == 'n' && isBlank(text[i + 2]) &&
        seen++ == index)
      return line;
  }
  return 0;
}

}  // namespace rt::obj
